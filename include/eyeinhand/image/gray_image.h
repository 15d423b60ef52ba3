// A grayscale image: row-major samples, 8-bit (max_value 255) or 16-bit (up to 65535, e.g. a
// 16-bit PNG or a PGM with maxval > 255). Pixel (x, y) is column x, row y; pixel (0, 0) is the centre
// of the top-left pixel, so pixel i covers [i - 0.5, i + 0.5] (docs/conventions.md).
#pragma once

#include <cstdint>
#include <vector>

#include "eyeinhand/util/error.h"

namespace eyeinhand {

struct GrayImage {
  int width = 0;
  int height = 0;
  int max_value = 255;           // white; 255 for 8-bit images, 65535 for 16-bit PNG
  std::vector<uint16_t> pixels;  // width * height samples, row-major

  GrayImage() = default;
  GrayImage(int w, int h, int max_val = 255, uint16_t fill = 0)
      : width(w), height(h), max_value(max_val), pixels(static_cast<size_t>(w) * h, fill) {
    EYEINHAND_CHECK(w >= 0 && h >= 0 && max_val >= 1 && max_val <= 65535,
                    "bad image size " << w << "x" << h << " or max_value " << max_val);
  }

  bool empty() const { return width == 0 || height == 0; }
  int BitDepth() const { return max_value > 255 ? 16 : 8; }
  uint16_t operator()(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
  uint16_t& operator()(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
  const uint16_t* Row(int y) const { return pixels.data() + static_cast<size_t>(y) * width; }
  uint16_t* Row(int y) { return pixels.data() + static_cast<size_t>(y) * width; }
};

}  // namespace eyeinhand
