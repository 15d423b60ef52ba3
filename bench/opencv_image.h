// eyeinhand images as OpenCV matrices, for the image benchmarks' peers (peer only).
#pragma once

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/core.hpp>

#include <cstdint>

#include "eyeinhand/image/gray_image.h"

namespace eyeinhand::bench {

// The 8-bit CV_8U matrix of `image` (a 16-bit image scaled to 0..255; an 8-bit one copied).
inline cv::Mat ToMat(const GrayImage& image) {
  cv::Mat m(image.height, image.width, CV_8U);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      m.at<uint8_t>(y, x) = static_cast<uint8_t>(image(x, y) * 255 / image.max_value);
  return m;
}

}  // namespace eyeinhand::bench
#endif
