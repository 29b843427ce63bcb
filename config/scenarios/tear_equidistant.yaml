# Fig. 3.28: two points of the top edge at equal distances from the start of
# the tear (a small notch between them) are pulled apart on the table; the
# tear runs down the perpendicular bisector of the two points (x = 5 cm) and
# splits the sheet in two. Tearing on the physical layer (geometric off).
# exact_hessian: the pulled sheet is in tension, where the exact stretching
# Hessian is positive definite and Newton needs a third fewer iterations;
# with the geometric layer on it stays off.
name: tear_equidistant
description: two pulling points equidistant from a notch tear the sheet along their bisector
seed: 0
sheet:
  outline: [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.052, 0.1], [0.05, 0.097], [0.048, 0.1], [0.0, 0.1]]
  paper: printer
  params: {geometric: false, tearing: true, exact_hessian: true}
rate: 60
interpolation: linear
handles:
  - {id: a, pattern_point: [0.03, 0.1], keyframes: [{t: 0.0, position: [0.03, 0.1, 0.0005]}, {t: 3.0, position: [-0.03, 0.1, 0.0005]}]}
  - {id: b, pattern_point: [0.07, 0.1], keyframes: [{t: 0.0, position: [0.07, 0.1, 0.0005]}, {t: 3.0, position: [0.13, 0.1, 0.0005]}]}
duration: 3.0
