# A smooth cylinder: the left and right edges, five fingers each, come 10 %
# closer and are held. One curved region with parallel rulings, no singular
# point (the first half of cylinder_second_bend; Fig. 2.26 row 2 for the
# smooth case).
name: cylinder_bend
description: opposite edges 10 % closer, a smooth cylinder
seed: 0
sheet: {size: [0.10, 0.10], paper: printer}
rate: 60
interpolation: linear
handles:
  - {id: l0, pattern_point: [0.0, 0.0], keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0005]}, {t: 1.0, position: [0.005, 0.0, 0.0005]}]}
  - {id: l1, pattern_point: [0.0, 0.025], keyframes: [{t: 0.0, position: [0.0, 0.025, 0.0005]}, {t: 1.0, position: [0.005, 0.025, 0.0005]}]}
  - {id: l2, pattern_point: [0.0, 0.05], keyframes: [{t: 0.0, position: [0.0, 0.05, 0.0005]}, {t: 1.0, position: [0.005, 0.05, 0.0005]}]}
  - {id: l3, pattern_point: [0.0, 0.075], keyframes: [{t: 0.0, position: [0.0, 0.075, 0.0005]}, {t: 1.0, position: [0.005, 0.075, 0.0005]}]}
  - {id: l4, pattern_point: [0.0, 0.10], keyframes: [{t: 0.0, position: [0.0, 0.10, 0.0005]}, {t: 1.0, position: [0.005, 0.10, 0.0005]}]}
  - {id: r0, pattern_point: [0.1, 0.0], keyframes: [{t: 0.0, position: [0.1, 0.0, 0.0005]}, {t: 1.0, position: [0.095, 0.0, 0.0005]}]}
  - {id: r1, pattern_point: [0.1, 0.025], keyframes: [{t: 0.0, position: [0.1, 0.025, 0.0005]}, {t: 1.0, position: [0.095, 0.025, 0.0005]}]}
  - {id: r2, pattern_point: [0.1, 0.05], keyframes: [{t: 0.0, position: [0.1, 0.05, 0.0005]}, {t: 1.0, position: [0.095, 0.05, 0.0005]}]}
  - {id: r3, pattern_point: [0.1, 0.075], keyframes: [{t: 0.0, position: [0.1, 0.075, 0.0005]}, {t: 1.0, position: [0.095, 0.075, 0.0005]}]}
  - {id: r4, pattern_point: [0.1, 0.10], keyframes: [{t: 0.0, position: [0.1, 0.10, 0.0005]}, {t: 1.0, position: [0.095, 0.10, 0.0005]}]}
duration: 2.0
