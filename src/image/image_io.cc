#include "eyeinhand/image/image_io.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include "image_io_internal.h"

namespace eyeinhand {

using image_io_internal::Failure;

bool ImageReadOptions::IsValid(std::string* why) const {
  std::string w;
  if (max_pixels < 1) w = "max_pixels must be >= 1";
  else if (max_file_bytes < 1) w = "max_file_bytes must be >= 1";
  if (why) *why = w;
  return w.empty();
}

namespace image_io_internal {

std::string CheckDeclaredSize(int64_t width, int64_t height, __int128 raw_bytes, int64_t file_bytes,
                              bool compressed, const ImageReadOptions& o) {
  if (width < 1 || height < 1)
    return "invalid image size " + std::to_string(width) + "x" + std::to_string(height);
  // width * height can exceed 2^63 (both < 2^32): compared by division.
  if (width > o.max_pixels / height)
    return "image size " + std::to_string(width) + "x" + std::to_string(height) + " exceeds the limit of " +
           std::to_string(o.max_pixels) + " pixels";
  const int64_t room = compressed ? kMaxExpansion * file_bytes + kExpansionSlack : file_bytes;
  if (raw_bytes > room)
    return "truncated file: the header declares " + std::to_string(width) + "x" + std::to_string(height) +
           " pixels (" + std::to_string(static_cast<int64_t>(std::min<__int128>(raw_bytes, INT64_MAX))) +
           " bytes of data) but the file has " +
           std::to_string(file_bytes) + " bytes";
  return "";
}

}  // namespace image_io_internal

namespace {

enum class Sniffed { kPng, kJpeg, kTiff, kBmp, kNetpbm, kUnknown };

Sniffed Sniff(std::span<const uint8_t> b) {
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() >= 8 && std::memcmp(b.data(), kPng, 8) == 0) return Sniffed::kPng;
  if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return Sniffed::kJpeg;
  if (b.size() >= 4 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) ||
                        (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42)))
    return Sniffed::kTiff;
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return Sniffed::kBmp;
  if (b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '7') return Sniffed::kNetpbm;
  return Sniffed::kUnknown;
}

constexpr size_t kSniffBytes = 8;

}  // namespace

ImageReadResult DecodeImage(std::span<const uint8_t> bytes, const std::string& name,
                            const ImageReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return Failure(name + ": image read options: " + why);
  if (bytes.empty()) return Failure(name + ": empty file");
  if (static_cast<int64_t>(bytes.size()) > options.max_file_bytes)
    return Failure(name + ": file of " + std::to_string(bytes.size()) + " bytes exceeds the limit of " +
                   std::to_string(options.max_file_bytes) + " bytes");
  switch (Sniff(bytes)) {
    case Sniffed::kPng: return image_io_internal::DecodePng(bytes, name, options);
    case Sniffed::kJpeg: return image_io_internal::DecodeJpeg(bytes, name, options);
    case Sniffed::kTiff: return image_io_internal::DecodeTiff(bytes, name, options);
    case Sniffed::kBmp: return image_io_internal::DecodeBmp(bytes, name, options);
    case Sniffed::kNetpbm: return image_io_internal::DecodeNetpbm(bytes, name, options);
    case Sniffed::kUnknown: break;
  }
  return Failure(name + ": not a JPEG, TIFF, PNG, BMP, PGM or PPM file (unknown magic bytes)");
}

ImageReadResult ReadImage(const std::string& path, const ImageReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return Failure(path + ": image read options: " + why);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return Failure(path + ": cannot open file");
  if (S_ISDIR(st.st_mode)) return Failure(path + ": is a directory, not an image file");
  const bool regular = S_ISREG(st.st_mode);
  if (regular && st.st_size > options.max_file_bytes)
    return Failure(path + ": file of " + std::to_string(st.st_size) + " bytes exceeds the limit of " +
                   std::to_string(options.max_file_bytes) + " bytes");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return Failure(path + ": cannot open file");
  // The magic bytes first: a device or pipe of something else (/dev/zero) is refused after 8 bytes.
  std::vector<uint8_t> bytes(kSniffBytes);
  size_t n = std::fread(bytes.data(), 1, kSniffBytes, f.get());
  bytes.resize(n);
  if (n == 0) return Failure(path + (std::ferror(f.get()) ? ": read error" : ": empty file"));
  if (Sniff(bytes) == Sniffed::kUnknown && n == kSniffBytes)
    return Failure(path + ": not a JPEG, TIFF, PNG, BMP, PGM or PPM file (unknown magic bytes)");
  const size_t limit = static_cast<size_t>(options.max_file_bytes);
  if (regular) bytes.reserve(std::min<size_t>(static_cast<size_t>(st.st_size), limit));
  uint8_t chunk[65536];
  while (n == kSniffBytes) {  // else the file ended within the magic bytes
    const size_t got = std::fread(chunk, 1, sizeof(chunk), f.get());
    if (got == 0) break;
    if (bytes.size() + got > limit)
      return Failure(path + ": file exceeds the limit of " + std::to_string(options.max_file_bytes) + " bytes");
    bytes.insert(bytes.end(), chunk, chunk + got);
  }
  if (std::ferror(f.get())) return Failure(path + ": read error");
  return DecodeImage(bytes, path, options);
}

ImageEncodeResult EncodeImage(const GrayImage& image, ImageFormat format) {
  ImageEncodeResult r;
  if (image.empty() || image.pixels.size() != static_cast<size_t>(image.width) * image.height) {
    r.message = "cannot encode an empty or inconsistent image";
    return r;
  }
  if (format == ImageFormat::kPgm) {
    const bool wide = image.max_value > 255;
    r.bytes = "P5\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n" +
              std::to_string(image.max_value) + "\n";
    r.bytes.reserve(r.bytes.size() + image.pixels.size() * (wide ? 2 : 1));
    for (uint16_t v : image.pixels) {
      if (wide) r.bytes.push_back(static_cast<char>(v >> 8));
      r.bytes.push_back(static_cast<char>(v & 0xff));
    }
    r.status = Status::kOk;
    return r;
  }
  std::string message;
  if (!image_io_internal::EncodePngBytes(image, &r.bytes, &message)) {
    r.bytes.clear();
    r.message = "PNG encoding failed: " + message;
    return r;
  }
  r.status = Status::kOk;
  return r;
}

bool ImageFormatFromPath(const std::string& path, ImageFormat* format) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") *format = ImageFormat::kPng;
  else if (ext == ".pgm") *format = ImageFormat::kPgm;
  else return false;
  return true;
}

ImageWriteResult WriteImage(const std::string& path, const GrayImage& image) {
  ImageWriteResult r;
  ImageFormat format;
  if (!ImageFormatFromPath(path, &format)) {
    r.message = path + ": unknown image extension (use .png or .pgm)";
    return r;
  }
  const ImageEncodeResult enc = EncodeImage(image, format);
  if (!enc.IsUsable()) {
    r.message = path + ": " + enc.message;
    return r;
  }
  std::ofstream out(path, std::ios::binary);
  out.write(enc.bytes.data(), static_cast<std::streamsize>(enc.bytes.size()));
  if (!out) {
    r.message = path + ": cannot write file";
    return r;
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand
