# Fig. 2.21, bottom row: a singular point is created (first_sharp_feature),
# then the constrained points at the back are unloaded (all but the left
# fingers let go at 2.6 s). The sheet straightens, the singular point stays.
name: singular_unload
description: a singular point, then the fingers at the back let go
seed: 0
sheet:
  size: [0.1, 0.1]
  paper: printer
rate: 60
interpolation: linear
handles:
- id: left_near
  pattern_point: [0.0, 0.0]
  keyframes:
  - t: 0.0
    position: [0.0, 0.0, 0.0005]
  - t: 1.0
    position: [0.01, 0.0, 0.0005]
- id: left_far
  pattern_point: [0.0, 0.1]
  keyframes:
  - t: 0.0
    position: [0.0, 0.1, 0.0005]
  - t: 1.0
    position: [0.01, 0.1, 0.0005]
- id: mid_near
  pattern_point: [0.05, 0.0]
  keyframes:
  - t: 0.0
    position: [0.05, 0.0, 0.0005]
  events:
  - {t: 2.6, grip: false}
- id: mid_far
  pattern_point: [0.05, 0.1]
  keyframes:
  - t: 0.0
    position: [0.05, 0.1, 0.0005]
  events:
  - {t: 2.6, grip: false}
- id: right_near
  pattern_point: [0.1, 0.0]
  keyframes:
  - t: 0.0
    position: [0.1, 0.0, 0.0005]
  - t: 1.5
    position: [0.1, 0.0, 0.0005]
  - t: 2.5
    position: [0.0998, 0.005, 0.0005]
  events:
  - {t: 2.6, grip: false}
- id: right_far
  pattern_point: [0.1, 0.1]
  keyframes:
  - t: 0.0
    position: [0.1, 0.1, 0.0005]
  - t: 1.5
    position: [0.1, 0.1, 0.0005]
  - t: 2.5
    position: [0.0998, 0.095, 0.0005]
  events:
  - {t: 2.6, grip: false}
duration: 4.5
