// Shared pieces of the image decoders (image_io*.cc): failures, the declared-size check, and the
// colour-to-gray conversion every decoder uses.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "eyeinhand/image/image_io.h"

namespace eyeinhand::image_io_internal {

inline ImageReadResult Failure(std::string message) {
  ImageReadResult r;
  r.status = Status::kInvalidInput;
  r.message = std::move(message);
  return r;
}

// Checks a header's declared size before allocation: both sides positive, the pixel count within
// options.max_pixels, and `raw_bytes` (the decoded data the header implies) within what a file of
// `file_bytes` can hold: exactly (`compressed` false) or at most kMaxExpansion times plus
// kExpansionSlack. Returns "" when acceptable, else the reason (without the file name). `raw_bytes`
// is 128-bit: headers declare sizes (up to 2^32 per side, samples and bits per pixel) whose product
// needs more than 64 bits; callers compute it in __int128.
std::string CheckDeclaredSize(int64_t width, int64_t height, __int128 raw_bytes, int64_t file_bytes,
                              bool compressed, const ImageReadOptions& options);

// ITU-R BT.601 luma with OpenCV's 14-bit fixed-point weights (R 4899, G 9617, B 1868, sum 16384),
// rounded: the value cv::cvtColor(..., COLOR_RGB2GRAY) gives for 8- and 16-bit samples.
inline uint16_t RgbToGray(uint32_t r, uint32_t g, uint32_t b) {
  return static_cast<uint16_t>((r * 4899u + g * 9617u + b * 1868u + 8192u) >> 14);
}

ImageReadResult DecodePng(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o);
ImageReadResult DecodeJpeg(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o);
ImageReadResult DecodeTiff(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o);
ImageReadResult DecodeBmp(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o);
ImageReadResult DecodeNetpbm(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o);

// PNG writing (image_io_png.cc); `message` receives libpng's error.
bool EncodePngBytes(const GrayImage& image, std::string* out, std::string* message);

}  // namespace eyeinhand::image_io_internal
