# Crumpling and tearing in one session (the demo's). A 10 cm sheet with a
# small notch in its top edge: the bottom corners come 2 cm closer (the lower
# half buckles into a curved region), then one of them is pushed up across the
# rulings (singular points, sharp creases); then two points of the top edge,
# equidistant from the notch, are pulled apart (Fig. 3.28). Tears start at
# candidate points of the top edge and the borders and run down through the
# crumpled sheet, cutting across its regions, until it falls into pieces,
# which go on crumpling and tearing (geometric layer and tearing both on,
# Sec. 3.3.3).
name: crumple_tear
description: crumple the lower half, then tear the sheet from a notch through the creases
seed: 0
sheet:
  outline: [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.052, 0.1], [0.05, 0.097], [0.048, 0.1], [0.0, 0.1]]
  paper: printer
  params: {tearing: true}
rate: 60
interpolation: linear
handles:
  - id: a
    pattern_point: [0.035, 0.085]
    keyframes: [{t: 0.0, position: [0.035, 0.085, 0.0005]}, {t: 2.0, position: [0.035, 0.085, 0.0005]},
                {t: 4.5, position: [-0.005, 0.085, 0.0005]}]
  - id: b
    pattern_point: [0.065, 0.085]
    keyframes: [{t: 0.0, position: [0.065, 0.085, 0.0005]}, {t: 2.0, position: [0.065, 0.085, 0.0005]},
                {t: 4.5, position: [0.105, 0.085, 0.0005]}]
  - id: near_left
    pattern_point: [0.0, 0.0]
    keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0005]}, {t: 1.0, position: [0.01, 0.0, 0.0005]},
                {t: 2.0, position: [0.012, 0.008, 0.0005]}]
  - id: near_right
    pattern_point: [0.1, 0.0]
    keyframes: [{t: 0.0, position: [0.1, 0.0, 0.0005]}, {t: 1.0, position: [0.09, 0.0, 0.0005]}]
duration: 4.5
