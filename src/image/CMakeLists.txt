find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
find_package(apriltag REQUIRED)
eyeinhand_add_module(image DEPS camera geometry target LIBS PNG::PNG JPEG::JPEG TIFF::TIFF apriltag::apriltag)
