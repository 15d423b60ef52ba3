#include "eyeinhand/image/image_io.h"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace eyeinhand {
namespace {

ImageReadResult ReadFailure(Status status, std::string message) {
  ImageReadResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

// ---------------------------------------------------------------- PNG
// libpng reports errors by calling the error function, which must not return: it longjmps back to
// the setjmp in the Png* functions below. Those functions create no C++ object with a destructor
// between setjmp and the end of libpng use (the outputs live in the caller), so the jump skips
// nothing that needs cleaning up.
struct PngContext {
  char message[256] = {0};
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t offset = 0;
  std::string* out = nullptr;
};

void PngError(png_structp png, png_const_charp msg) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof(ctx->message), "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}
void PngWarning(png_structp, png_const_charp) {}

void PngReadData(png_structp png, png_bytep dst, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (ctx->offset + n > ctx->size) png_error(png, "truncated file (unexpected end of data)");
  std::memcpy(dst, ctx->data + ctx->offset, n);
  ctx->offset += n;
}

void PngWriteData(png_structp png, png_bytep src, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  ctx->out->append(reinterpret_cast<const char*>(src), n);
}
void PngFlush(png_structp) {}

// Decodes into *raw (8- or 16-bit big-endian gray rows); the vectors are owned by the caller.
bool PngDecodeRaw(PngContext* ctx, std::vector<uint8_t>* raw, std::vector<png_bytep>* rows,
                  int* width, int* height, int* depth) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, ctx, PngError, PngWarning);
  if (!png) {
    std::snprintf(ctx->message, sizeof(ctx->message), "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(ctx->message, sizeof(ctx->message), "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, ctx, PngReadData);
  png_set_user_limits(png, 1u << 15, 1u << 15);
  png_read_info(png, info);
  const png_byte color = png_get_color_type(png, info);
  const png_byte bits = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && bits < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  png_set_strip_alpha(png);
  if (color == PNG_COLOR_TYPE_RGB || color == PNG_COLOR_TYPE_RGB_ALPHA ||
      color == PNG_COLOR_TYPE_PALETTE)
    png_set_rgb_to_gray_fixed(png, 1, -1, -1);
  if (png_get_interlace_type(png, info) != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  *width = static_cast<int>(png_get_image_width(png, info));
  *height = static_cast<int>(png_get_image_height(png, info));
  *depth = png_get_bit_depth(png, info);
  const int channels = png_get_channels(png, info);
  if (channels != 1 || (*depth != 8 && *depth != 16)) {
    std::snprintf(ctx->message, sizeof(ctx->message),
                  "unsupported PNG layout after conversion (%d channels, %d bits)", channels, *depth);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  const size_t stride = png_get_rowbytes(png, info);
  raw->resize(stride * static_cast<size_t>(*height));
  rows->resize(*height);
  for (int y = 0; y < *height; ++y) (*rows)[y] = raw->data() + stride * y;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

ImageReadResult DecodePng(std::span<const uint8_t> bytes, const std::string& name) {
  PngContext ctx;
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  std::vector<uint8_t> raw;
  std::vector<png_bytep> rows;
  int w = 0, h = 0, depth = 0;
  if (!PngDecodeRaw(&ctx, &raw, &rows, &w, &h, &depth))
    return ReadFailure(Status::kInvalidInput, name + ": cannot decode PNG: " + ctx.message);
  ImageReadResult r;
  r.status = Status::kOk;
  r.image = GrayImage(w, h, depth == 16 ? 65535 : 255);
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = rows[y];
    uint16_t* dst = r.image.Row(y);
    if (depth == 16) {
      for (int x = 0; x < w; ++x) dst[x] = static_cast<uint16_t>((src[2 * x] << 8) | src[2 * x + 1]);
    } else {
      for (int x = 0; x < w; ++x) dst[x] = src[x];
    }
  }
  return r;
}

bool PngEncodeRaw(PngContext* ctx, const std::vector<png_bytep>* rows, int width, int height,
                  int depth) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, ctx, PngError, PngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, ctx, PngWriteData, PngFlush);
  png_set_IHDR(png, info, width, height, depth, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  png_write_image(png, const_cast<png_bytepp>(rows->data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// ---------------------------------------------------------------- PGM
struct PgmHeader {
  bool ascii = false;
  int width = 0, height = 0, maxval = 0;
  size_t data_offset = 0;
};

// Reads the next header integer, skipping whitespace and '#' comments.
bool PgmNextInt(std::span<const uint8_t> b, size_t* pos, long* value) {
  size_t i = *pos;
  while (i < b.size()) {
    if (b[i] == '#') {
      while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
    } else if (std::isspace(b[i])) {
      ++i;
    } else {
      break;
    }
  }
  if (i >= b.size() || !std::isdigit(b[i])) return false;
  long v = 0;
  while (i < b.size() && std::isdigit(b[i])) {
    v = v * 10 + (b[i] - '0');
    if (v > (1L << 30)) return false;
    ++i;
  }
  *pos = i;
  *value = v;
  return true;
}

ImageReadResult DecodePgm(std::span<const uint8_t> b, const std::string& name) {
  const bool ascii = b[1] == '2';
  size_t pos = 2;
  long w = 0, h = 0, maxval = 0;
  if (!PgmNextInt(b, &pos, &w) || !PgmNextInt(b, &pos, &h) || !PgmNextInt(b, &pos, &maxval))
    return ReadFailure(Status::kInvalidInput, name + ": malformed PGM header (width, height, maxval)");
  if (w <= 0 || h <= 0 || w > 32768 || h > 32768)
    return ReadFailure(Status::kInvalidInput,
                       name + ": unsupported PGM size " + std::to_string(w) + "x" + std::to_string(h));
  if (maxval < 1 || maxval > 65535)
    return ReadFailure(Status::kInvalidInput,
                       name + ": unsupported PGM maxval " + std::to_string(maxval) + " (1..65535)");
  ImageReadResult r;
  r.image = GrayImage(static_cast<int>(w), static_cast<int>(h), static_cast<int>(maxval));
  const size_t n = static_cast<size_t>(w) * h;
  if (!ascii) {
    if (pos >= b.size() || !std::isspace(b[pos]))
      return ReadFailure(Status::kInvalidInput, name + ": malformed PGM header (no whitespace before data)");
    ++pos;
    const size_t bps = maxval > 255 ? 2 : 1;
    if (b.size() - pos < n * bps)
      return ReadFailure(Status::kInvalidInput,
                         name + ": truncated PGM (" + std::to_string(b.size() - pos) + " data bytes, " +
                             std::to_string(n * bps) + " expected)");
    const uint8_t* d = b.data() + pos;
    for (size_t i = 0; i < n; ++i)
      r.image.pixels[i] = bps == 2 ? static_cast<uint16_t>((d[2 * i] << 8) | d[2 * i + 1]) : d[i];
  } else {
    for (size_t i = 0; i < n; ++i) {
      long v = 0;
      if (!PgmNextInt(b, &pos, &v))
        return ReadFailure(Status::kInvalidInput, name + ": truncated or malformed ASCII PGM at sample " +
                                                      std::to_string(i));
      if (v > maxval)
        return ReadFailure(Status::kInvalidInput, name + ": PGM sample " + std::to_string(i) +
                                                      " exceeds maxval");
      r.image.pixels[i] = static_cast<uint16_t>(v);
    }
  }
  for (uint16_t v : r.image.pixels)
    if (v > maxval) return ReadFailure(Status::kInvalidInput, name + ": PGM sample exceeds maxval");
  r.status = Status::kOk;
  return r;
}

}  // namespace

ImageReadResult DecodeImage(std::span<const uint8_t> bytes, const std::string& name) {
  static const uint8_t kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) return DecodePng(bytes, name);
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2'))
    return DecodePgm(bytes, name);
  if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] >= '1' && bytes[1] <= '7')
    return ReadFailure(Status::kInvalidInput,
                       name + ": unsupported Netpbm type P" + std::string(1, static_cast<char>(bytes[1])) +
                           " (only grayscale P5/P2)");
  if (bytes.empty()) return ReadFailure(Status::kInvalidInput, name + ": empty file");
  return ReadFailure(Status::kInvalidInput, name + ": not a PNG or PGM file (unknown magic bytes)");
}

ImageReadResult ReadImage(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return ReadFailure(Status::kInvalidInput, path + ": cannot open file");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return ReadFailure(Status::kInvalidInput, path + ": read error");
  return DecodeImage(bytes, path);
}

ImageEncodeResult EncodeImage(const GrayImage& image, ImageFormat format) {
  ImageEncodeResult r;
  if (image.empty() || image.pixels.size() != static_cast<size_t>(image.width) * image.height) {
    r.message = "cannot encode an empty or inconsistent image";
    return r;
  }
  const bool wide = image.max_value > 255;
  if (format == ImageFormat::kPgm) {
    r.bytes = "P5\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n" +
              std::to_string(image.max_value) + "\n";
    for (uint16_t v : image.pixels) {
      if (wide) r.bytes.push_back(static_cast<char>(v >> 8));
      r.bytes.push_back(static_cast<char>(v & 0xff));
    }
    r.status = Status::kOk;
    return r;
  }
  // PNG: 8-bit when max_value <= 255 (samples stored as is), else 16-bit rescaled to 65535.
  const int depth = wide ? 16 : 8;
  const size_t stride = static_cast<size_t>(image.width) * (wide ? 2 : 1);
  std::vector<uint8_t> raw(stride * image.height);
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y) {
    rows[y] = raw.data() + stride * y;
    const uint16_t* src = image.Row(y);
    for (int x = 0; x < image.width; ++x) {
      if (wide) {
        const uint32_t v = image.max_value == 65535
                               ? src[x]
                               : (static_cast<uint32_t>(src[x]) * 65535u + image.max_value / 2) /
                                     image.max_value;
        rows[y][2 * x] = static_cast<uint8_t>(v >> 8);
        rows[y][2 * x + 1] = static_cast<uint8_t>(v & 0xff);
      } else {
        rows[y][x] = static_cast<uint8_t>(std::min<uint16_t>(src[x], 255));
      }
    }
  }
  PngContext ctx;
  ctx.out = &r.bytes;
  if (!PngEncodeRaw(&ctx, &rows, image.width, image.height, depth)) {
    r.bytes.clear();
    r.message = std::string("PNG encoding failed: ") + ctx.message;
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
