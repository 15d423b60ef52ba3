image_width: 256
image_height: 256
camera_name: camera
camera_matrix:
  rows: 3
  cols: 3
  data: [409.7230838904814, 0, 116.25588170434038, 0, 512.6932474682186, 142.72209756798878, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.00020515876236113715, 0, 0, 0, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [409.7230838904814, 0, 116.25588170434038, 0, 0, 512.6932474682186, 142.72209756798878, 0, 0, 0, 1, 0]
