// Reading and writing grayscale images.
//
// Reading (docs/image.md): JPEG (libjpeg-turbo: baseline and progressive, 8-bit gray or colour),
// TIFF (libtiff: 1/8/16-bit gray, RGB and palette; uncompressed, LZW, Deflate, PackBits, JPEG),
// PNG (libpng: every colour type, 8/16-bit), BMP (1/4/8-bit palette, 24/32-bit, uncompressed) and
// Netpbm PGM/PPM (P2/P5/P3/P6, maxval 1..65535). The format is chosen by the magic bytes, never by
// the extension. Colour becomes gray with the ITU-R BT.601 weights 0.299 R + 0.587 G + 0.114 B in
// OpenCV's fixed-point form (cv::cvtColor RGB2GRAY); a colour JPEG gives its decoded luma Y, which
// is the same combination (what cv::imread(..., IMREAD_GRAYSCALE) returns). 16-bit samples stay
// 16-bit (max_value 65535, or the PGM/PPM maxval).
//
// Limits (ImageReadOptions) are checked on the declared size, before anything of the image's size is
// allocated: the file size, the pixel count, and for every format that the declared data can fit in
// the file (exactly for uncompressed data; at most kMaxExpansion raw bytes per compressed byte, more
// than any of the codecs can produce), so a "bomb" header or a truncated file with a huge header is
// refused at once. Expected failures (missing, unreadable, truncated, corrupt, unsupported or too
// large files) return a result with a status and a one-line message naming the file; nothing throws,
// prints or aborts (the C libraries' errors are caught with setjmp/longjmp error managers).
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

struct ImageReadOptions {
  // Largest image accepted, width x height. The default, 2^26 (8192 x 8192), is 128 MiB of 16-bit
  // samples: far above calibration cameras, far below a machine's memory.
  int64_t max_pixels = int64_t{1} << 26;
  // Largest file read, in bytes (256 MiB). A non-regular file (pipe, device) is read up to this.
  int64_t max_file_bytes = int64_t{1} << 28;
  bool IsValid(std::string* why = nullptr) const;
};

// No decoder here expands a compressed byte into more than this many raw bytes (Deflate's limit is
// about 1032, LZW's about 1400 with 12-bit codes, PackBits' 64; a JPEG codes an 8x8 block in at
// least one bit, 512 samples per byte). A declared image needing more raw bytes than
// kMaxExpansion * file size + kExpansionSlack is refused before decoding.
inline constexpr int64_t kMaxExpansion = 2048;
inline constexpr int64_t kExpansionSlack = 65536;

struct ImageReadResult : ResultStatus {
  GrayImage image;
};

// Reads an image file of any supported format.
ImageReadResult ReadImage(const std::string& path, const ImageReadOptions& options = {});
// Decodes the bytes of an image file; `name` is used in messages.
ImageReadResult DecodeImage(std::span<const uint8_t> bytes, const std::string& name = "image",
                            const ImageReadOptions& options = {});

struct ImageEncodeResult : ResultStatus {
  std::string bytes;  // the encoded file
};

ImageEncodeResult EncodeImage(const GrayImage& image, ImageFormat format);
// Format from the extension of `path` (case-insensitive ".png" or ".pgm"); false if neither.
bool ImageFormatFromPath(const std::string& path, ImageFormat* format);

struct ImageWriteResult : ResultStatus {
};
// Encodes by extension and writes the file (not atomically; the CLI uses EncodeImage instead).
ImageWriteResult WriteImage(const std::string& path, const GrayImage& image);

}  // namespace eyeinhand
