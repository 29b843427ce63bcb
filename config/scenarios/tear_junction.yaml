# Fig. 3.26: two hands, each two fingers (index, thumb) on the left and right
# of a 10 cm sheet, bend it into a cylinder (the hands come 3 cm closer and
# tilt up); then each hand turns about its far finger so the near border is
# flattened and pulled 5 % past its length while the far border stays bent. The tear starts
# on the near half, where a part a hand keeps flat meets the bend: a junction
# point or the edge of a finger's flat patch (crumpling and tearing coupled:
# geometric layer on).
name: tear_junction
description: a bent sheet flattened along one border until it tears at a junction
seed: 0
sheet:
  size: [0.10, 0.10]
  paper: printer
  params: {tearing: true}
rate: 60
interpolation: linear
handles:
  - id: left_near
    pattern_point: [0.01, 0.025]
    keyframes:
      - {t: 0.0, position: [0.01, 0.025, 0.0005]}
      - {t: 1.0, position: [0.025, 0.025, 0.006], rpy: [0, -0.5, 0]}
      - {t: 2.5, position: [0.008, 0.025, 0.0005], rpy: [0, 0, 0]}
  - id: left_far
    pattern_point: [0.01, 0.075]
    keyframes:
      - {t: 0.0, position: [0.01, 0.075, 0.0005]}
      - {t: 1.0, position: [0.025, 0.075, 0.006], rpy: [0, -0.5, 0]}
      - {t: 2.5, position: [0.025, 0.075, 0.006], rpy: [0, -0.5, 0]}
  - id: right_near
    pattern_point: [0.09, 0.025]
    keyframes:
      - {t: 0.0, position: [0.09, 0.025, 0.0005]}
      - {t: 1.0, position: [0.075, 0.025, 0.006], rpy: [0, 0.5, 0]}
      - {t: 2.5, position: [0.092, 0.025, 0.0005], rpy: [0, 0, 0]}
  - id: right_far
    pattern_point: [0.09, 0.075]
    keyframes:
      - {t: 0.0, position: [0.09, 0.075, 0.0005]}
      - {t: 1.0, position: [0.075, 0.075, 0.006], rpy: [0, 0.5, 0]}
      - {t: 2.5, position: [0.075, 0.075, 0.006], rpy: [0, 0.5, 0]}
duration: 2.3
