// PNG through libpng. libpng reports errors by calling the error function, which must not return:
// it longjmps back to the setjmp in PngDecode / PngEncode. Those functions create no C++ object with
// a destructor between setjmp and the end of libpng use (the outputs live in the caller), so the jump
// skips nothing that needs cleaning up.
#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <vector>

#include "image_io_internal.h"

namespace eyeinhand::image_io_internal {
namespace {

struct PngContext {
  char message[256] = {0};
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t offset = 0;
  std::string* out = nullptr;
};

uint32_t Be32(const uint8_t* p) { return (static_cast<uint32_t>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]; }

void PngError(png_structp png, png_const_charp msg) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof(ctx->message), "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}
void PngWarning(png_structp, png_const_charp) {}

void PngReadData(png_structp png, png_bytep dst, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (n > ctx->size - ctx->offset) png_error(png, "truncated file (unexpected end of data)");
  std::memcpy(dst, ctx->data + ctx->offset, n);
  ctx->offset += n;
}

void PngWriteData(png_structp png, png_bytep src, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  ctx->out->append(reinterpret_cast<const char*>(src), n);
}
void PngFlush(png_structp) {}

// Decodes into *raw (rows of 1 or 3 samples per pixel, 8-bit or 16-bit big-endian); the vectors are
// owned by the caller.
bool PngDecode(PngContext* ctx, std::vector<uint8_t>* raw, std::vector<png_bytep>* rows, int* width,
               int* height, int* depth, int* channels) {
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
  png_set_user_limits(png, 0x7fffffff, 0x7fffffff);  // the size was checked from IHDR by the caller
  png_read_info(png, info);
  const int file_depth = png_get_bit_depth(png, info);
  const png_byte color = png_get_color_type(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && file_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  png_set_strip_alpha(png);  // tRNS is ignored: transparency says nothing about the scene's grey level
  if (png_get_interlace_type(png, info) != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  *width = static_cast<int>(png_get_image_width(png, info));
  *height = static_cast<int>(png_get_image_height(png, info));
  *depth = png_get_bit_depth(png, info);
  *channels = png_get_channels(png, info);
  if ((*channels != 1 && *channels != 3) || (*depth != 8 && *depth != 16)) {
    std::snprintf(ctx->message, sizeof(ctx->message),
                  "unsupported PNG layout after conversion (%d channels, %d bits)", *channels, *depth);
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

bool PngEncode(PngContext* ctx, const std::vector<png_bytep>* rows, int width, int height, int depth) {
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

}  // namespace

ImageReadResult DecodePng(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o) {
  PngContext ctx;
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  // The size from IHDR (signature, chunk length and type, then width, height, bit depth, colour type)
  // before libpng reads any further: a header-only "bomb" stops here.
  if (bytes.size() < 33 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
    return Failure(name + ": cannot decode PNG: truncated file or no IHDR chunk first");
  const int64_t w = Be32(&bytes[16]), h = Be32(&bytes[20]);
  const int bits = bytes[24], colour = bytes[25];
  const int channels = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
  const __int128 raw_bytes = (static_cast<__int128>(w) * bits * channels + 7) / 8 * h + h;  // + a filter byte a row
  const std::string why = CheckDeclaredSize(w, h, raw_bytes, static_cast<int64_t>(bytes.size()), /*compressed=*/true, o);
  if (!why.empty()) return Failure(name + ": cannot decode PNG: " + why);
  std::vector<uint8_t> raw;
  std::vector<png_bytep> rows;
  int width = 0, height = 0, depth = 0, out_channels = 0;
  if (!PngDecode(&ctx, &raw, &rows, &width, &height, &depth, &out_channels))
    return Failure(name + ": cannot decode PNG: " + ctx.message);
  ImageReadResult r;
  r.status = Status::kOk;
  r.image = GrayImage(width, height, depth == 16 ? 65535 : 255);
  for (int y = 0; y < height; ++y) {
    const uint8_t* src = rows[y];
    uint16_t* dst = r.image.Row(y);
    auto sample = [&](int i) -> uint32_t {
      return depth == 16 ? static_cast<uint32_t>((src[2 * i] << 8) | src[2 * i + 1]) : src[i];
    };
    if (out_channels == 1) {
      for (int x = 0; x < width; ++x) dst[x] = static_cast<uint16_t>(sample(x));
    } else {
      for (int x = 0; x < width; ++x) dst[x] = RgbToGray(sample(3 * x), sample(3 * x + 1), sample(3 * x + 2));
    }
  }
  return r;
}

bool EncodePngBytes(const GrayImage& image, std::string* out, std::string* message) {
  // 8-bit when max_value <= 255 (samples stored as is), else 16-bit rescaled to 65535.
  const bool wide = image.max_value > 255;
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
  ctx.out = out;
  if (!PngEncode(&ctx, &rows, image.width, image.height, depth)) {
    *message = ctx.message;
    return false;
  }
  return true;
}

}  // namespace eyeinhand::image_io_internal
