# A handle that appears late, releases and grips again elsewhere in time:
# the handle lifecycle every consumer must accept.
name: regrip
description: one finger holds, a second appears, releases and re-grips
seed: 0
sheet:
  outline: [[0.0, 0.0], [0.148, 0.0], [0.148, 0.105], [0.0, 0.105]]
  paper: writing
rate: 30
handles:
  - id: anchor
    pattern_point: [0.02, 0.02]
    interpolation: step
    keyframes: [{t: 0.0, position: [0.02, 0.02, 0.0]}]
  - id: picker
    pattern_point: [0.128, 0.085]
    keyframes:
      - {t: 0.5, position: [0.128, 0.085, 0.0]}
      - {t: 1.5, position: [0.10, 0.07, 0.03], orientation: [0.0, 0.2588190451, 0.0, 0.9659258263]}
    events:
      - {t: 1.0, grip: false}
      - {t: 1.25, grip: true}
duration: 2.0
