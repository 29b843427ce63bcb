# Fig. 3.2 / 3.10: two hands tear a sheet lying on a table, the procedural
# model of Sec. 3.2. Each hand is an index and a thumb; the hands turn apart
# (0.18 rad each over 3 s) about the middle of the top edge; the tear starts
# between where the rays thumb -> index leave the sheet, advances along
# C·(Δθ1·v1 + Δθ2·v2) (Eq. 3.1), and the paper between the thumbs rises into
# a cone.
name: two_hand_tear
description: two hands tear a sheet on a table (procedural two-hand model, Sec. 3.2)
seed: 0
sheet:
  size: [0.20, 0.15]
  paper: printer
  params: {mode: two_hand, geometric: false}
rate: 60
interpolation: linear
handles:
  - {id: left_index, pattern_point: [0.07, 0.13], keyframes: [{t: 0.0, position: [0.07000, 0.13000, 0.0]}, {t: 0.5, position: [0.07061, 0.12911, 0.0]}, {t: 1.0, position: [0.07125, 0.12824, 0.0]}, {t: 1.5, position: [0.07192, 0.12738, 0.0]}, {t: 2.0, position: [0.07261, 0.12655, 0.0]}, {t: 2.5, position: [0.07333, 0.12574, 0.0]}, {t: 3.0, position: [0.07407, 0.12495, 0.0]}]}
  - {id: left_thumb, pattern_point: [0.09, 0.11], keyframes: [{t: 0.0, position: [0.09000, 0.11000, 0.0]}, {t: 0.5, position: [0.09120, 0.10972, 0.0]}, {t: 1.0, position: [0.09242, 0.10947, 0.0]}, {t: 1.5, position: [0.09364, 0.10926, 0.0]}, {t: 2.0, position: [0.09486, 0.10909, 0.0]}, {t: 2.5, position: [0.09609, 0.10895, 0.0]}, {t: 3.0, position: [0.09732, 0.10886, 0.0]}]}
  - {id: right_index, pattern_point: [0.13, 0.13], keyframes: [{t: 0.0, position: [0.13000, 0.13000, 0.0]}, {t: 0.5, position: [0.12939, 0.12911, 0.0]}, {t: 1.0, position: [0.12875, 0.12824, 0.0]}, {t: 1.5, position: [0.12808, 0.12738, 0.0]}, {t: 2.0, position: [0.12739, 0.12655, 0.0]}, {t: 2.5, position: [0.12667, 0.12574, 0.0]}, {t: 3.0, position: [0.12593, 0.12495, 0.0]}]}
  - {id: right_thumb, pattern_point: [0.11, 0.11], keyframes: [{t: 0.0, position: [0.11000, 0.11000, 0.0]}, {t: 0.5, position: [0.10880, 0.10972, 0.0]}, {t: 1.0, position: [0.10758, 0.10947, 0.0]}, {t: 1.5, position: [0.10636, 0.10926, 0.0]}, {t: 2.0, position: [0.10514, 0.10909, 0.0]}, {t: 2.5, position: [0.10391, 0.10895, 0.0]}, {t: 3.0, position: [0.10268, 0.10886, 0.0]}]}
duration: 3.0
