# Fig. 2.26, last row: free play with three handles — a corner lifted and
# swung, another corner dragged on the table, the middle of an edge pushed in.
name: free_play
description: three handles playing with the sheet
seed: 0
sheet: {size: [0.10, 0.10], paper: printer}
rate: 60
interpolation: cubic
handles:
  - id: corner_lift
    pattern_point: [0.10, 0.10]
    keyframes:
      - {t: 0.0, position: [0.10, 0.10, 0.0005]}
      - {t: 1.0, position: [0.09, 0.09, 0.03], rpy: [0.3, -0.4, 0.0]}
      - {t: 2.0, position: [0.07, 0.10, 0.04], rpy: [0.6, -0.2, 0.3]}
      - {t: 3.0, position: [0.06, 0.08, 0.02], rpy: [0.2, -0.6, 0.0]}
  - id: corner_drag
    pattern_point: [0.0, 0.0]
    keyframes:
      - {t: 0.0, position: [0.0, 0.0, 0.0005]}
      - {t: 1.5, position: [0.01, 0.005, 0.0005]}
      - {t: 3.0, position: [0.015, 0.0, 0.0005]}
  - id: edge_push
    pattern_point: [0.05, 0.0]
    keyframes:
      - {t: 0.0, position: [0.05, 0.0, 0.0005]}
      - {t: 1.0, position: [0.05, 0.0, 0.0005]}
      - {t: 2.5, position: [0.05, 0.012, 0.0005]}
duration: 3.5
