%YAML:1.0
---
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 640., 0., 642., 0., 641., 478., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 12
   dt: d
   data: [ 0.62, 0.11, 8e-4, -6e-4, 0.004, 0.95, 0.25, 0.02, 2e-3, -4e-4, -1.5e-3, 3e-4 ]
