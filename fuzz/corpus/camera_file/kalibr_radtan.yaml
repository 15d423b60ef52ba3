cam0:
  camera_model: pinhole
  intrinsics: [409.7230838904814, 512.6932474682186, 116.25588170434038, 142.72209756798878]
  distortion_model: radtan
  distortion_coeffs: [-0.00020515876236113715, 0, 0, 0]
  resolution: [256, 256]
