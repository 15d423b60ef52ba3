<?xml version="1.0"?>
<opencv_storage>
<image_width>256</image_width>
<image_height>256</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    4.0972308389048140e+02 0.0000000000000000e+00 1.1625588170434038e+02 0.0000000000000000e+00 5.1269324746821860e+02 1.4272209756798878e+02 0.0000000000000000e+00 0.0000000000000000e+00 1.0000000000000000e+00</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>5</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -2.0515876236113715e-04 0.0000000000000000e+00 0.0000000000000000e+00 0.0000000000000000e+00 0.0000000000000000e+00</data></distortion_coefficients>
</opencv_storage>
