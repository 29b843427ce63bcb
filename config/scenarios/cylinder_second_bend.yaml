# Fig. 2.26, first row: the sheet is wrapped smoothly into a cylinder (left
# and right edges, five fingers each, 10 % closer), then bent a second time,
# orthogonally to the cylinder axis: the far corners are lowered towards the
# near edge and lifted, which the cylinder's straight rulings cannot follow
# without singular points.
name: cylinder_second_bend
description: a cylinder, then a second bend across its axis
seed: 0
sheet: {size: [0.10, 0.10], paper: printer}
rate: 60
interpolation: linear
handles:
  - {id: l0, pattern_point: [0.0, 0.0], keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0005]}, {t: 1.0, position: [0.005, 0.0, 0.0005]}]}
  - {id: l1, pattern_point: [0.0, 0.025], keyframes: [{t: 0.0, position: [0.0, 0.025, 0.0005]}, {t: 1.0, position: [0.005, 0.025, 0.0005]}], events: [{t: 1.2, grip: false}]}
  - {id: l2, pattern_point: [0.0, 0.05], keyframes: [{t: 0.0, position: [0.0, 0.05, 0.0005]}, {t: 1.0, position: [0.005, 0.05, 0.0005]}]}
  - {id: l3, pattern_point: [0.0, 0.075], keyframes: [{t: 0.0, position: [0.0, 0.075, 0.0005]}, {t: 1.0, position: [0.005, 0.075, 0.0005]}], events: [{t: 1.2, grip: false}]}
  - id: l4
    pattern_point: [0.0, 0.10]
    keyframes: [{t: 0.0, position: [0.0, 0.10, 0.0005]}, {t: 1.0, position: [0.005, 0.10, 0.0005]},
                {t: 1.3, position: [0.005, 0.10, 0.0005]}, {t: 2.8, position: [0.005, 0.09, 0.015], rpy: [0.5, 0.0, 0.0]}]
  - {id: r0, pattern_point: [0.1, 0.0], keyframes: [{t: 0.0, position: [0.1, 0.0, 0.0005]}, {t: 1.0, position: [0.095, 0.0, 0.0005]}]}
  - {id: r1, pattern_point: [0.1, 0.025], keyframes: [{t: 0.0, position: [0.1, 0.025, 0.0005]}, {t: 1.0, position: [0.095, 0.025, 0.0005]}], events: [{t: 1.2, grip: false}]}
  - {id: r2, pattern_point: [0.1, 0.05], keyframes: [{t: 0.0, position: [0.1, 0.05, 0.0005]}, {t: 1.0, position: [0.095, 0.05, 0.0005]}]}
  - {id: r3, pattern_point: [0.1, 0.075], keyframes: [{t: 0.0, position: [0.1, 0.075, 0.0005]}, {t: 1.0, position: [0.095, 0.075, 0.0005]}], events: [{t: 1.2, grip: false}]}
  - id: r4
    pattern_point: [0.1, 0.10]
    keyframes: [{t: 0.0, position: [0.1, 0.10, 0.0005]}, {t: 1.0, position: [0.095, 0.10, 0.0005]},
                {t: 1.3, position: [0.095, 0.10, 0.0005]}, {t: 2.8, position: [0.095, 0.09, 0.015], rpy: [0.5, 0.0, 0.0]}]
duration: 3.2
