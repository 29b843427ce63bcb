# Fig. 4.21: an A4 sheet held by two corners is lifted from the table and
# lightly shaken. Its regions flex and flap; each sound's resonators are the
# regions the event sets vibrating, sized by their area (Eq. 4.1).
name: shake
description: an A4 sheet held by two corners, lifted and lightly shaken (Fig. 4.21)
seed: 0
sheet: {size: [0.21, 0.297], paper: printer}
rate: 60
interpolation: cubic
handles:
  - id: corner0
    pattern_point: [0.0, 0.297]
    keyframes:
      - {t: 0.0, position: [0.0, 0.297, 0.0005]}
      - {t: 1.0, position: [0.0, 0.24, 0.22]}
      - {t: 1.125, position: [0.0, 0.24, 0.240]}
      - {t: 1.25, position: [0.0, 0.24, 0.200]}
      - {t: 1.375, position: [0.0, 0.24, 0.240]}
      - {t: 1.5, position: [0.0, 0.24, 0.200]}
      - {t: 1.625, position: [0.0, 0.24, 0.240]}
      - {t: 1.75, position: [0.0, 0.24, 0.200]}
      - {t: 1.875, position: [0.0, 0.24, 0.240]}
      - {t: 2.0, position: [0.0, 0.24, 0.200]}
      - {t: 2.125, position: [0.0, 0.24, 0.240]}
      - {t: 2.25, position: [0.0, 0.24, 0.200]}
      - {t: 2.375, position: [0.0, 0.24, 0.240]}
      - {t: 2.5, position: [0.0, 0.24, 0.200]}
      - {t: 2.625, position: [0.0, 0.24, 0.240]}
      - {t: 2.75, position: [0.0, 0.24, 0.200]}
      - {t: 2.875, position: [0.0, 0.24, 0.240]}
      - {t: 3.0, position: [0.0, 0.24, 0.200]}
  - id: corner1
    pattern_point: [0.21, 0.297]
    keyframes:
      - {t: 0.0, position: [0.21, 0.297, 0.0005]}
      - {t: 1.0, position: [0.21, 0.24, 0.22]}
      - {t: 1.125, position: [0.21, 0.24, 0.240]}
      - {t: 1.25, position: [0.21, 0.24, 0.200]}
      - {t: 1.375, position: [0.21, 0.24, 0.240]}
      - {t: 1.5, position: [0.21, 0.24, 0.200]}
      - {t: 1.625, position: [0.21, 0.24, 0.240]}
      - {t: 1.75, position: [0.21, 0.24, 0.200]}
      - {t: 1.875, position: [0.21, 0.24, 0.240]}
      - {t: 2.0, position: [0.21, 0.24, 0.200]}
      - {t: 2.125, position: [0.21, 0.24, 0.240]}
      - {t: 2.25, position: [0.21, 0.24, 0.200]}
      - {t: 2.375, position: [0.21, 0.24, 0.240]}
      - {t: 2.5, position: [0.21, 0.24, 0.200]}
      - {t: 2.625, position: [0.21, 0.24, 0.240]}
      - {t: 2.75, position: [0.21, 0.24, 0.200]}
      - {t: 2.875, position: [0.21, 0.24, 0.240]}
      - {t: 3.0, position: [0.21, 0.24, 0.200]}
duration: 3.0
