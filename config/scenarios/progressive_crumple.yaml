# Fig. 2.26, third row: a progressive crumple. Eight fingers around the
# border (corners and edge middles) move in towards the centre in turns,
# lifting, so singular points accumulate (the thesis reaches
# 15–21).
# The fingers pinch (grip_radius 0: each holds its point only). Pressing
# fingers hold a flat tangent-plane patch each (Sec. 2.3.1); these stay level
# while they lift and close in, which no isometric sheet can follow: with them
# a quarter of S_P's vertices are held and c_mean is 1.7–2.5 %.
name: progressive_crumple
description: eight fingers crumple the sheet progressively
seed: 0
sheet:
  size: [0.1, 0.1]
  paper: printer
  params: {grip_radius: 0.0}
rate: 60
interpolation: cubic
handles:
- id: c00
  pattern_point: [0.0, 0.0]
  keyframes:
  - t: 0.0
    position: [0.0, 0.0, 0.0005]
  - t: 1.5
    position: [0.0072, 0.006, 0.0026]
  - t: 4.0
    position: [0.015, 0.0132, 0.0074]
- id: c10
  pattern_point: [0.1, 0.0]
  keyframes:
  - t: 0.0
    position: [0.1, 0.0, 0.0005]
  - t: 2.0
    position: [0.0928, 0.0072, 0.0038]
  - t: 4.5
    position: [0.085, 0.0144, 0.0086]
- id: c11
  pattern_point: [0.1, 0.1]
  keyframes:
  - t: 0.0
    position: [0.1, 0.1, 0.0005]
  - t: 2.5
    position: [0.0916, 0.094, 0.0032]
  - t: 5.0
    position: [0.0844, 0.0856, 0.0098]
- id: c01
  pattern_point: [0.0, 0.1]
  keyframes:
  - t: 0.0
    position: [0.0, 0.1, 0.0005]
  - t: 3.0
    position: [0.0072, 0.0928, 0.0038]
  - t: 5.5
    position: [0.0156, 0.085, 0.0074]
- id: m0
  pattern_point: [0.05, 0.0]
  keyframes:
  - t: 0.0
    position: [0.05, 0.0, 0.0005]
  - t: 1.0
    position: [0.05, 0.0, 0.0005]
  - t: 3.5
    position: [0.05, 0.0084, 0.0038]
  - t: 5.5
    position: [0.05, 0.0132, 0.0062]
- id: m1
  pattern_point: [0.1, 0.05]
  keyframes:
  - t: 0.0
    position: [0.1, 0.05, 0.0005]
  - t: 1.5
    position: [0.1, 0.05, 0.0005]
  - t: 4.0
    position: [0.0922, 0.05, 0.0044]
  - t: 6.0
    position: [0.0868, 0.05, 0.0074]
- id: m2
  pattern_point: [0.05, 0.1]
  keyframes:
  - t: 0.0
    position: [0.05, 0.1, 0.0005]
  - t: 2.0
    position: [0.05, 0.1, 0.0005]
  - t: 4.5
    position: [0.05, 0.0916, 0.0038]
  - t: 6.0
    position: [0.05, 0.0868, 0.0068]
- id: m3
  pattern_point: [0.0, 0.05]
  keyframes:
  - t: 0.0
    position: [0.0, 0.05, 0.0005]
  - t: 2.5
    position: [0.0, 0.05, 0.0005]
  - t: 5.0
    position: [0.0078, 0.05, 0.0044]
  - t: 6.0
    position: [0.012, 0.05, 0.0062]
duration: 6.5
