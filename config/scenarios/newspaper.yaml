# Fig. 2.26, fourth row: newspaper with a crease already set in the middle.
# The crease (damaged, rest angle 0.6 rad) decides how the sheet deforms
# when two corners are lifted and brought together.
name: newspaper
description: a pre-creased sheet, two corners lifted and brought together
seed: 0
sheet:
  size: [0.10, 0.10]
  paper: printer
  creases:
    - {from: [0.05, 0.0], to: [0.05, 0.10], angle: 0.6}
rate: 60
interpolation: cubic
handles:
  - {id: anchor_a, pattern_point: [0.0, 0.0], keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0005]}]}
  - {id: anchor_b, pattern_point: [0.0, 0.10], keyframes: [{t: 0.0, position: [0.0, 0.10, 0.0005]}]}
  - id: lift_a
    pattern_point: [0.10, 0.0]
    keyframes: [{t: 0.0, position: [0.10, 0.0, 0.0005]}, {t: 2.0, position: [0.08, 0.01, 0.03], rpy: [0.0, -0.6, 0.0]}]
  - id: lift_b
    pattern_point: [0.10, 0.10]
    keyframes: [{t: 0.0, position: [0.10, 0.10, 0.0005]}, {t: 2.0, position: [0.08, 0.09, 0.03], rpy: [0.0, -0.6, 0.0]}]
duration: 2.5
