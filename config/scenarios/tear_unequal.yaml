# Fig. 3.29: two points of the top edge at different distances from the start
# of the tear (2 cm and 4 cm from the notch, on a 14 × 10 cm sheet) are pulled apart on the table;
# the tear curves, its tangent at each point along the bisector of the
# directions to the two points (Roman's hyperbolae). Physical layer only.
# exact_hessian: the pulled sheet is in tension, where the exact stretching
# Hessian is positive definite and Newton needs a third fewer iterations;
# with the geometric layer on it stays off.
name: tear_unequal
description: "two pulling points at different distances from a notch - the tear curves, its tangent on the bisector of the directions to them (Fig. 3.29)"
seed: 0
sheet:
  outline: [[0.0, 0.0], [0.14, 0.0], [0.14, 0.1], [0.052, 0.1], [0.05, 0.097], [0.048, 0.1], [0.0, 0.1]]
  paper: printer
  params: {geometric: false, tearing: true, exact_hessian: true}
rate: 60
interpolation: linear
handles:
  - {id: a, pattern_point: [0.03, 0.1], keyframes: [{t: 0.0, position: [0.03, 0.1, 0.0005]}, {t: 3.0, position: [-0.03, 0.1, 0.0005]}]}
  - {id: b, pattern_point: [0.09, 0.1], keyframes: [{t: 0.0, position: [0.09, 0.1, 0.0005]}, {t: 3.0, position: [0.15, 0.1, 0.0005]}]}
duration: 3.0
