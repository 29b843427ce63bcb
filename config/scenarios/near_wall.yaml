# Fig. 4.19: a sheet held up by its top edge is wiggled in front of a wall and
# carried away from it. The wall is a mirror plane of the sound (Sec. 4.3.4):
# its image source, delayed by 2d/c, notches the sound at multiples of c/(2d),
# and the notch falls in pitch as the distance d grows.
name: near_wall
description: a hanging sheet wiggled in front of a wall, then carried away from it (Fig. 4.19)
seed: 0
sheet: {size: [0.10, 0.10], paper: printer}
sound:
  walls: [0.0, 0.20, 0.0, 0.0, -1.0, 0.0]     # the plane y = 0.20 m, facing the listener
rate: 60
interpolation: cubic
handles:
  - id: top0
    pattern_point: [0.02, 0.10]
    keyframes:
      - {t: 0.0, position: [0.02, 0.10, 0.0005]}
      - {t: 0.8, position: [0.02, 0.16, 0.14]}
      - {t: 0.95, position: [0.02, 0.16, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 1.1, position: [0.02, 0.16, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 1.25, position: [0.02, 0.16, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 1.4, position: [0.02, 0.16, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 1.55, position: [0.02, 0.148, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 1.7, position: [0.02, 0.136, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 1.85, position: [0.02, 0.124, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.0, position: [0.02, 0.112, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 2.15, position: [0.02, 0.1, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.3, position: [0.02, 0.088, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 2.45, position: [0.02, 0.076, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.6, position: [0.02, 0.064, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 2.75, position: [0.02, 0.052, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.9, position: [0.02, 0.04, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 3.05, position: [0.02, 0.028, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 3.2, position: [0.02, 0.016, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 3.35, position: [0.02, 0.004, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 3.5, position: [0.02, -0.008, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 3.65, position: [0.02, -0.02, 0.14], rpy: [0.6, 0.0, 0.0]}
  - id: top1
    pattern_point: [0.08, 0.10]
    keyframes:
      - {t: 0.0, position: [0.08, 0.10, 0.0005]}
      - {t: 0.8, position: [0.08, 0.16, 0.14]}
      - {t: 0.95, position: [0.08, 0.16, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 1.1, position: [0.08, 0.16, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 1.25, position: [0.08, 0.16, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 1.4, position: [0.08, 0.16, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 1.55, position: [0.08, 0.148, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 1.7, position: [0.08, 0.136, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 1.85, position: [0.08, 0.124, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.0, position: [0.08, 0.112, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 2.15, position: [0.08, 0.1, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.3, position: [0.08, 0.088, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 2.45, position: [0.08, 0.076, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.6, position: [0.08, 0.064, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 2.75, position: [0.08, 0.052, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 2.9, position: [0.08, 0.04, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 3.05, position: [0.08, 0.028, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 3.2, position: [0.08, 0.016, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 3.35, position: [0.08, 0.004, 0.14], rpy: [0.6, 0.0, 0.0]}
      - {t: 3.5, position: [0.08, -0.008, 0.14], rpy: [-0.6, 0.0, 0.0]}
      - {t: 3.65, position: [0.08, -0.02, 0.14], rpy: [0.6, 0.0, 0.0]}
duration: 3.6
