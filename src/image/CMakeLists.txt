find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
eyeinhand_add_module(image DEPS camera LIBS PNG::PNG JPEG::JPEG TIFF::TIFF)
