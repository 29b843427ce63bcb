# The peers' first scenario (bench/peers.py, issue 8): a 10 cm sheet on the
# table, its two opposite edges each held by three fingers (corners and
# middle), brought 10 % closer over 1 s with gravity on, then held for 0.5 s.
# The sheet arches into one smooth cylinder: any crease or zig-zag here is an
# artefact of the simulator.
name: edge_squeeze
description: two opposite edges held and brought 10 % closer over 1 s
seed: 0
sheet:
  size: [0.10, 0.10]
  paper: printer
rate: 60
interpolation: linear
handles:
  - id: left_near
    pattern_point: [0.0, 0.0]
    keyframes: [{t: 0.0, position: [0.0, 0.0, 0.0005]}, {t: 1.0, position: [0.005, 0.0, 0.0005]}]
  - id: left_mid
    pattern_point: [0.0, 0.05]
    keyframes: [{t: 0.0, position: [0.0, 0.05, 0.0005]}, {t: 1.0, position: [0.005, 0.05, 0.0005]}]
  - id: left_far
    pattern_point: [0.0, 0.10]
    keyframes: [{t: 0.0, position: [0.0, 0.10, 0.0005]}, {t: 1.0, position: [0.005, 0.10, 0.0005]}]
  - id: right_near
    pattern_point: [0.10, 0.0]
    keyframes: [{t: 0.0, position: [0.10, 0.0, 0.0005]}, {t: 1.0, position: [0.095, 0.0, 0.0005]}]
  - id: right_mid
    pattern_point: [0.10, 0.05]
    keyframes: [{t: 0.0, position: [0.10, 0.05, 0.0005]}, {t: 1.0, position: [0.095, 0.05, 0.0005]}]
  - id: right_far
    pattern_point: [0.10, 0.10]
    keyframes: [{t: 0.0, position: [0.10, 0.10, 0.0005]}, {t: 1.0, position: [0.095, 0.10, 0.0005]}]
duration: 1.5
