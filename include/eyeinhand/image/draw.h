// Overlays for a person to look at (`eyeinhand detect --draw DIR`): an RGB canvas made from a gray
// image, crosses, lines, small text (a 3 x 5 pixel font for digits, ',' and '-'), and an RGB PNG
// encoder (libpng, 8-bit, no alpha).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/image/chessboard_detector.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row-major
  using Colour = std::array<uint8_t, 3>;
  void Set(int x, int y, const Colour& c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    std::copy(c.begin(), c.end(), rgb.begin() + (static_cast<size_t>(y) * width + x) * 3);
  }
};

RgbImage ToRgb(const GrayImage& gray);  // scaled to 8 bits
void DrawLine(RgbImage* img, Eigen::Vector2d a, Eigen::Vector2d b, const RgbImage::Colour& c);
void DrawCross(RgbImage* img, const Eigen::Vector2d& p, int half, const RgbImage::Colour& c);
// Text with its top-left at (x, y), `scale` pixels per font dot; characters outside the font skip.
void DrawText(RgbImage* img, int x, int y, const std::string& text, int scale, const RgbImage::Colour& c);

// Detected chessboard: rows joined by lines (one colour per row, like OpenCV's drawing), a cross
// per corner, "r,c" beside each, corner (0, 0) circled by a square.
void DrawChessboard(RgbImage* img, const ChessboardDetection& detection);

struct RgbEncodeResult : ResultStatus {
  std::string bytes;
};
RgbEncodeResult EncodeRgbPng(const RgbImage& image);

}  // namespace eyeinhand
