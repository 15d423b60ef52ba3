#include "eyeinhand/image/draw.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace eyeinhand {
namespace {

int Lit(const RgbImage& img) {
  int n = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) n += img.rgb[i] != 0;
  return n;
}

RgbImage Blank() {
  RgbImage img;
  img.width = 64;
  img.height = 48;
  img.rgb.assign(64 * 48 * 3, 0);
  return img;
}

TEST(DrawLine, DrawsEveryPixelAlongTheLineAndNothingForFarAwayEnds) {
  RgbImage img = Blank();
  DrawLine(&img, {2, 10}, {41, 10}, {255, 0, 0});
  EXPECT_EQ(Lit(img), 40);  // pixels 2 .. 41 of row 10
  for (int x = 2; x <= 41; ++x) EXPECT_EQ(img.rgb[(10 * 64 + x) * 3], 255) << x;
  // A short line at 2^32 + 20 px: its pixel indices do not fit an int (it wrapped around to x = 20).
  RgbImage far = Blank();
  DrawLine(&far, {4294967296.0 + 20, 10}, {4294967296.0 + 30, 10}, {255, 0, 0});
  EXPECT_EQ(Lit(far), 0);
}

}  // namespace
}  // namespace eyeinhand
