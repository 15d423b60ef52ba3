#include "eyeinhand/image/draw.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>

namespace eyeinhand {
namespace {

// 3 x 5 font, one row per 3-bit group, top row first.
int Glyph(char ch, int row) {
  static const uint8_t digits[10][5] = {{7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7},
                                        {5, 5, 7, 1, 1}, {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1},
                                        {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};
  if (ch >= '0' && ch <= '9') return digits[ch - '0'][row];
  if (ch == ',') return row == 3 ? 2 : row == 4 ? 4 : 0;
  if (ch == '-') return row == 2 ? 7 : 0;
  return -1;
}

void PngWrite(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}
void PngFlushNone(png_structp) {}
void PngFail(png_structp png, png_const_charp) { std::longjmp(png_jmpbuf(png), 1); }
void PngWarnNone(png_structp, png_const_charp) {}

}  // namespace

RgbImage ToRgb(const GrayImage& gray) {
  RgbImage out;
  out.width = gray.width;
  out.height = gray.height;
  out.rgb.resize(static_cast<size_t>(gray.width) * gray.height * 3);
  for (size_t i = 0; i < gray.pixels.size(); ++i) {
    const uint8_t v = static_cast<uint8_t>(gray.pixels[i] * 255 / gray.max_value);
    out.rgb[3 * i] = out.rgb[3 * i + 1] = out.rgb[3 * i + 2] = v;
  }
  return out;
}

void DrawLine(RgbImage* img, Eigen::Vector2d a, Eigen::Vector2d b, const RgbImage::Colour& c) {
  const double len = (b - a).norm();
  // Longer lines, or ends far outside any image, are not drawn: a pixel index must fit an int
  // (a point at 1e12 px would wrap around into the image).
  if (!std::isfinite(len) || len > 1e5 || a.cwiseAbs().maxCoeff() > 1e6) return;
  const int n = std::max(1, static_cast<int>(std::ceil(len)));
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
    img->Set(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())), c);
  }
}

void DrawCross(RgbImage* img, const Eigen::Vector2d& p, int half, const RgbImage::Colour& c) {
  DrawLine(img, p - Eigen::Vector2d(half, 0), p + Eigen::Vector2d(half, 0), c);
  DrawLine(img, p - Eigen::Vector2d(0, half), p + Eigen::Vector2d(0, half), c);
}

void DrawText(RgbImage* img, int x, int y, const std::string& text, int scale, const RgbImage::Colour& c) {
  for (char ch : text) {
    if (Glyph(ch, 0) < 0) continue;
    for (int row = 0; row < 5; ++row)
      for (int col = 0; col < 3; ++col)
        if (Glyph(ch, row) & (4 >> col))
          for (int dy = 0; dy < scale; ++dy)
            for (int dx = 0; dx < scale; ++dx) img->Set(x + col * scale + dx, y + row * scale + dy, c);
    x += 4 * scale;
  }
}

void DrawChessboard(RgbImage* img, const ChessboardDetection& d) {
  static const RgbImage::Colour palette[6] = {{255, 0, 0}, {255, 128, 0}, {200, 200, 0}, {0, 200, 0}, {0, 160, 255}, {200, 0, 255}};
  for (size_t k = 0; k < d.corners.size(); ++k) {
    const auto& c = d.corners[k];
    const RgbImage::Colour col = palette[c.row % 6];
    if (k + 1 < d.corners.size()) DrawLine(img, c.px, d.corners[k + 1].px, col);
    DrawCross(img, c.px, 4, col);
    DrawText(img, static_cast<int>(c.px.x()) + 3, static_cast<int>(c.px.y()) + 3,
             std::to_string(c.row) + "," + std::to_string(c.col), 1, {255, 255, 0});
    if (c.row == 0 && c.col == 0) {
      const Eigen::Vector2d p = c.px;
      for (int s : {-7, 7}) {
        DrawLine(img, p + Eigen::Vector2d(-7, s), p + Eigen::Vector2d(7, s), {255, 0, 255});
        DrawLine(img, p + Eigen::Vector2d(s, -7), p + Eigen::Vector2d(s, 7), {255, 0, 255});
      }
    }
  }
}

RgbEncodeResult EncodeRgbPng(const RgbImage& image) {
  RgbEncodeResult r;
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    r.message = "RGB image: bad size";
    return r;
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, PngFail, PngWarnNone);
  if (!png) {
    r.message = "PNG: out of memory";
    return r;
  }
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y)
    rows[y] = const_cast<png_bytep>(image.rgb.data() + static_cast<size_t>(y) * image.width * 3);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    r.message = "PNG: encoding failed";
    return r;
  }
  png_set_write_fn(png, &r.bytes, PngWrite, PngFlushNone);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand
