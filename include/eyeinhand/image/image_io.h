// Reading and writing grayscale images: PNG (libpng) and PGM (binary P5 and ASCII P2).
//
// Reading: the format is chosen by the file's magic bytes, not its extension. PNG of any colour type
// is converted to gray: palette and low-bit-depth gray are expanded, alpha is dropped, RGB becomes
// luminance (libpng's rgb_to_gray, ITU-R 709 weights); 16-bit PNG stays 16-bit (max_value 65535).
// PGM keeps its maxval (1..65535). Expected failures (missing, unreadable, truncated, corrupt or
// unsupported files) return a result with a status and a one-line message naming the file; nothing
// throws, prints or aborts (libpng errors are caught with its setjmp mechanism).
//
// Writing: PNG (8-bit when max_value <= 255, else 16-bit) or PGM P5, by the file's extension
// (".png", ".pgm"); Encode* give the bytes, so that callers can write files atomically.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

enum class ImageFormat { kPng, kPgm };

struct ImageReadResult {
  Status status = Status::kInvalidInput;
  std::string message;
  GrayImage image;
  bool IsUsable() const { return status == Status::kOk; }
};

// Reads a PNG or PGM file.
ImageReadResult ReadImage(const std::string& path);
// Decodes PNG or PGM bytes; `name` is used in messages.
ImageReadResult DecodeImage(std::span<const uint8_t> bytes, const std::string& name = "image");

struct ImageEncodeResult {
  Status status = Status::kInvalidInput;
  std::string message;
  std::string bytes;  // the encoded file
  bool IsUsable() const { return status == Status::kOk; }
};

ImageEncodeResult EncodeImage(const GrayImage& image, ImageFormat format);
// Format from the extension of `path` (case-insensitive ".png" or ".pgm"); false if neither.
bool ImageFormatFromPath(const std::string& path, ImageFormat* format);

struct ImageWriteResult {
  Status status = Status::kInvalidInput;
  std::string message;
  bool IsUsable() const { return status == Status::kOk; }
};
// Encodes by extension and writes the file (not atomically; the CLI uses EncodeImage instead).
ImageWriteResult WriteImage(const std::string& path, const GrayImage& image);

}  // namespace eyeinhand
