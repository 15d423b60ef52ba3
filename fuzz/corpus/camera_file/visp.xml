<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <image_width>256</image_width>
    <image_height>256</image_height>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>409.7230838904814</px>
      <py>512.6932474682186</py>
      <u0>116.25588170434038</u0>
      <v0>142.72209756798878</v0>
      <kud>-0.00020515876236113715</kud>
      <kdu>0.00020517315597791481</kdu>
    </model>
  </camera>
</root>
