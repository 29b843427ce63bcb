# Fig. 2.21, top row: a smooth strip twisted continuously towards a Moebius
# band. The near end is held by two fingers; the far end's fingers turn about
# the strip's axis (their tangent planes with them) and come closer, so the
# strip must be segmented into several generalised cones (Sec. 2.5.2).
name: twisted_strip
description: a strip twisted by its far end
seed: 0
sheet: {size: [0.12, 0.03], paper: printer}
rate: 60
interpolation: linear
handles:
  - {id: near_a, pattern_point: [0.0, 0.0], keyframes: [{t: 0.0, position: [0.0, 0.0, 0.02]}]}
  - {id: near_b, pattern_point: [0.0, 0.03], keyframes: [{t: 0.0, position: [0.0, 0.03, 0.02]}]}
  - id: far_a
    pattern_point: [0.12, 0.0]
    keyframes:
      - {t: 0.00, position: [0.12000, 0.00000, 0.02000], rpy: [0.0000, 0.0, 0.0]}
      - {t: 0.25, position: [0.11875, 0.00029, 0.01707], rpy: [0.1963, 0.0, 0.0]}
      - {t: 0.50, position: [0.11750, 0.00114, 0.01426], rpy: [0.3927, 0.0, 0.0]}
      - {t: 0.75, position: [0.11625, 0.00253, 0.01167], rpy: [0.5890, 0.0, 0.0]}
      - {t: 1.00, position: [0.11500, 0.00439, 0.00939], rpy: [0.7854, 0.0, 0.0]}
      - {t: 1.25, position: [0.11375, 0.00667, 0.00753], rpy: [0.9817, 0.0, 0.0]}
      - {t: 1.50, position: [0.11250, 0.00926, 0.00614], rpy: [1.1781, 0.0, 0.0]}
      - {t: 1.75, position: [0.11125, 0.01207, 0.00529], rpy: [1.3744, 0.0, 0.0]}
      - {t: 2.00, position: [0.11000, 0.01500, 0.00500], rpy: [1.5708, 0.0, 0.0]}
      - {t: 2.25, position: [0.10875, 0.01793, 0.00529], rpy: [1.7671, 0.0, 0.0]}
      - {t: 2.50, position: [0.10750, 0.02074, 0.00614], rpy: [1.9635, 0.0, 0.0]}
      - {t: 2.75, position: [0.10625, 0.02333, 0.00753], rpy: [2.1598, 0.0, 0.0]}
      - {t: 3.00, position: [0.10500, 0.02561, 0.00939], rpy: [2.3562, 0.0, 0.0]}
  - id: far_b
    pattern_point: [0.12, 0.03]
    keyframes:
      - {t: 0.00, position: [0.12000, 0.03000, 0.02000], rpy: [0.0000, 0.0, 0.0]}
      - {t: 0.25, position: [0.11875, 0.02971, 0.02293], rpy: [0.1963, 0.0, 0.0]}
      - {t: 0.50, position: [0.11750, 0.02886, 0.02574], rpy: [0.3927, 0.0, 0.0]}
      - {t: 0.75, position: [0.11625, 0.02747, 0.02833], rpy: [0.5890, 0.0, 0.0]}
      - {t: 1.00, position: [0.11500, 0.02561, 0.03061], rpy: [0.7854, 0.0, 0.0]}
      - {t: 1.25, position: [0.11375, 0.02333, 0.03247], rpy: [0.9817, 0.0, 0.0]}
      - {t: 1.50, position: [0.11250, 0.02074, 0.03386], rpy: [1.1781, 0.0, 0.0]}
      - {t: 1.75, position: [0.11125, 0.01793, 0.03471], rpy: [1.3744, 0.0, 0.0]}
      - {t: 2.00, position: [0.11000, 0.01500, 0.03500], rpy: [1.5708, 0.0, 0.0]}
      - {t: 2.25, position: [0.10875, 0.01207, 0.03471], rpy: [1.7671, 0.0, 0.0]}
      - {t: 2.50, position: [0.10750, 0.00926, 0.03386], rpy: [1.9635, 0.0, 0.0]}
      - {t: 2.75, position: [0.10625, 0.00667, 0.03247], rpy: [2.1598, 0.0, 0.0]}
      - {t: 3.00, position: [0.10500, 0.00439, 0.03061], rpy: [2.3562, 0.0, 0.0]}
duration: 3.5
