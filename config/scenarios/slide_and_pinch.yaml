# Fig. 4.4: the back edge of a sheet is held on the table while the front edge
# slides toward it, so the sheet arches (friction on the table, its pitch
# shifting as the table's image source moves, Sec. 4.3.4); then the back edge
# is let go and the front edge pinched, and the back stands up (the "flap").
name: slide_and_pinch
description: front edge slides toward the held back edge, then back released and front pinched (Fig. 4.4)
seed: 0
sheet: {size: [0.15, 0.10], paper: printer}
rate: 60
interpolation: cubic
handles:
  - {id: back0, pattern_point: [0.0, 0.02], keyframes: [{t: 0.0, position: [0.0, 0.02, 0.0005]}], events: [{t: 2.0, grip: false}]}
  - {id: back1, pattern_point: [0.0, 0.05], keyframes: [{t: 0.0, position: [0.0, 0.05, 0.0005]}], events: [{t: 2.0, grip: false}]}
  - {id: back2, pattern_point: [0.0, 0.08], keyframes: [{t: 0.0, position: [0.0, 0.08, 0.0005]}], events: [{t: 2.0, grip: false}]}
  - id: front0
    pattern_point: [0.15, 0.02]
    keyframes:
      - {t: 0.0, position: [0.15, 0.02, 0.0005]}
      - {t: 1.8, position: [0.11, 0.02, 0.0005]}
      - {t: 2.0, position: [0.11, 0.02, 0.0005]}
      - {t: 2.5, position: [0.11, 0.035, 0.006]}
  - id: front1
    pattern_point: [0.15, 0.05]
    keyframes:
      - {t: 0.0, position: [0.15, 0.05, 0.0005]}
      - {t: 1.8, position: [0.11, 0.05, 0.0005]}
      - {t: 2.0, position: [0.11, 0.05, 0.0005]}
      - {t: 2.5, position: [0.11, 0.05, 0.006]}
  - id: front2
    pattern_point: [0.15, 0.08]
    keyframes:
      - {t: 0.0, position: [0.15, 0.08, 0.0005]}
      - {t: 1.8, position: [0.11, 0.08, 0.0005]}
      - {t: 2.0, position: [0.11, 0.08, 0.0005]}
      - {t: 2.5, position: [0.11, 0.065, 0.006]}
duration: 3.3
