# Two fingers pick a 10 cm sheet up by its near corners, bring them closer
# so the sheet bends, tilt one finger, then let go of one corner.
name: two_corner_lift
description: lift by two corners, bend, tilt, release one
seed: 0
sheet:
  size: [0.10, 0.10]
  paper: printer
rate: 60
interpolation: cubic
handles:
  - id: left
    pattern_point: [0.0, 0.0]
    keyframes:
      - {t: 0.0, position: [0.0, 0.0, 0.0]}
      - {t: 1.0, position: [0.01, 0.0, 0.04]}
      - {t: 2.0, position: [0.02, 0.0, 0.05]}
  - id: right
    pattern_point: [0.10, 0.0]
    keyframes:
      - {t: 0.0, position: [0.10, 0.0, 0.0]}
      - {t: 1.0, position: [0.09, 0.0, 0.04]}
      - {t: 2.0, position: [0.08, 0.0, 0.05], rpy: [0.0, 0.4, 0.0]}
    events:
      - {t: 2.5, grip: false}
duration: 3.0
