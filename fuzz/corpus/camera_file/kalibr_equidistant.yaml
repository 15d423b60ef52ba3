cam0:
  camera_model: pinhole
  intrinsics: [330.0, 331.0, 642.0, 478.0]
  distortion_model: equidistant
  distortion_coeffs: [0.03, -0.01, 0.004, -0.001]
  resolution: [1280, 960]
