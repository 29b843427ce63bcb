# The first-sharp-feature set-up of Sec. 2.6.1, first half: a 10 cm sheet
# held along two opposite edges, which come 10 % closer.
name: compress_edges
description: opposite edges held and brought 10 % closer
seed: 0
sheet:
  size: [0.10, 0.10]
  paper: printer
rate: 60
interpolation: linear
handles:
  - id: left_near
    pattern_point: [0.0, 0.0]
    keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0]}, {t: 2.0, position: [0.005, 0.0, 0.0]}]
  - id: left_far
    pattern_point: [0.0, 0.10]
    keyframes: [{t: 0.0, position: [0.0, 0.10, 0.0]}, {t: 2.0, position: [0.005, 0.10, 0.0]}]
  - id: right_near
    pattern_point: [0.10, 0.0]
    keyframes: [{t: 0.0, position: [0.10, 0.0, 0.0]}, {t: 2.0, position: [0.095, 0.0, 0.0]}]
  - id: right_far
    pattern_point: [0.10, 0.10]
    keyframes: [{t: 0.0, position: [0.10, 0.10, 0.0]}, {t: 2.0, position: [0.095, 0.10, 0.0]}]
duration: 2.5
