cam0:
  camera_model: eucm
  intrinsics: [0.6, 1.1, 350.0, 351.0, 642.0, 478.0]
  distortion_model: none
  distortion_coeffs: []
  resolution: [1280, 960]
