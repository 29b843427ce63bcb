# The first-sharp-feature experiment of Sec. 2.6.1 (Fig. 2.13, 2.20): a 10 cm
# sheet on the table, held at its corners, at the middles of two edges and
# at its centre.
# The left side is pushed 10 % closer (the left half arches into a cylinder:
# one curved region, parallel rulings), then the right side is squeezed
# orthogonally (its corners 5 mm inwards, keeping their distance to the
# middle handles): the flat right half must bend across the cylinder's rulings,
# and a singular point appears near the first strongly bent ruling (e_sing),
# spread across it by sigma.
name: first_sharp_feature
description: left side 10 % closer, then an orthogonal squeeze of the right side
seed: 0
sheet:
  size: [0.10, 0.10]
  paper: printer
rate: 60
interpolation: linear
handles:
  - id: left_near
    pattern_point: [0.0, 0.0]
    keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0005]}, {t: 1.0, position: [0.01, 0.0, 0.0005]}]
  - id: left_far
    pattern_point: [0.0, 0.10]
    keyframes: [{t: 0.0, position: [0.0, 0.10, 0.0005]}, {t: 1.0, position: [0.01, 0.10, 0.0005]}]
  - id: mid_near
    pattern_point: [0.05, 0.0]
    keyframes: [{t: 0.0, position: [0.05, 0.0, 0.0005]}]
  - id: mid_far
    pattern_point: [0.05, 0.10]
    keyframes: [{t: 0.0, position: [0.05, 0.10, 0.0005]}]
  - id: right_near
    pattern_point: [0.10, 0.0]
    keyframes: [{t: 0.0, position: [0.10, 0.0, 0.0005]}, {t: 1.5, position: [0.10, 0.0, 0.0005]},
                {t: 2.5, position: [0.0998, 0.005, 0.0005]}]
  - id: right_far
    pattern_point: [0.10, 0.10]
    keyframes: [{t: 0.0, position: [0.10, 0.10, 0.0005]}, {t: 1.5, position: [0.10, 0.10, 0.0005]},
                {t: 2.5, position: [0.0998, 0.095, 0.0005]}]
duration: 2.8
