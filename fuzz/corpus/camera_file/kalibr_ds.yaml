cam0:
  camera_model: ds
  intrinsics: [-0.2, 0.6, 350.0, 351.0, 642.0, 478.0]
  distortion_model: none
  distortion_coeffs: []
  resolution: [1280, 960]
