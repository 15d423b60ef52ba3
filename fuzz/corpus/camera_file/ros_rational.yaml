image_width: 1280
image_height: 960
camera_name: wrist
camera_matrix:
  rows: 3
  cols: 3
  data: [640, 0, 642, 0, 641, 478, 0, 0, 1]
distortion_model: rational_polynomial
distortion_coefficients:
  rows: 1
  cols: 8
  data: [0.62, 0.11, 8e-4, -6e-4, 0.004, 0.95, 0.25, 0.02]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [640, 0, 642, 0, 0, 641, 478, 0, 0, 0, 1, 0]
