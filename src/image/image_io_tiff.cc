// TIFF through libtiff, read from memory (TIFFClientOpenExt). libtiff reports errors through the
// handlers of TIFFOpenOptions, which record the first message (nothing is printed) and return; it
// never exits. Its largest single allocation is capped (TIFFOpenOptionsSetMaxSingleMemAlloc), and
// the declared size is checked before the image is allocated.
#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "image_io_internal.h"

namespace eyeinhand::image_io_internal {
namespace {

struct TiffSource {
  const uint8_t* data = nullptr;
  uint64_t size = 0;
  uint64_t pos = 0;
  char message[512] = {0};
};

tmsize_t TiffRead(thandle_t h, void* dst, tmsize_t n) {
  auto* s = static_cast<TiffSource*>(h);
  if (n <= 0 || s->pos >= s->size) return 0;
  const uint64_t k = std::min<uint64_t>(static_cast<uint64_t>(n), s->size - s->pos);
  std::memcpy(dst, s->data + s->pos, k);
  s->pos += k;
  return static_cast<tmsize_t>(k);
}
tmsize_t TiffWrite(thandle_t, void*, tmsize_t) { return 0; }
toff_t TiffSeek(thandle_t h, toff_t off, int whence) {
  auto* s = static_cast<TiffSource*>(h);
  uint64_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? s->pos : s->size;
  s->pos = base + off;  // a position past the end reads 0 bytes
  return s->pos;
}
int TiffClose(thandle_t) { return 0; }
toff_t TiffSize(thandle_t h) { return static_cast<TiffSource*>(h)->size; }
int TiffMap(thandle_t h, void** base, toff_t* size) {
  auto* s = static_cast<TiffSource*>(h);
  *base = const_cast<uint8_t*>(s->data);  // read-only: the file is opened with mode "r"
  *size = s->size;
  return 1;
}
void TiffUnmap(thandle_t, void*, toff_t) {}

int TiffError(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  auto* s = static_cast<TiffSource*>(user);
  if (s->message[0] == 0) {
    char text[400];
    std::vsnprintf(text, sizeof(text), fmt, ap);
    std::snprintf(s->message, sizeof(s->message), "%s%s%s", module ? module : "", module ? ": " : "", text);
  }
  return 1;  // handled: libtiff's global handler (stderr) is not called
}
int TiffWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
struct OptionsFree {
  void operator()(TIFFOpenOptions* o) const { TIFFOpenOptionsFree(o); }
};

// Unpacks `count` samples of `bits` (1, 2, 4, 8 or 16; 16-bit in host order, as libtiff returns them).
void Unpack(const uint8_t* src, int64_t count, int bits, uint16_t* dst) {
  if (bits == 8) {
    for (int64_t i = 0; i < count; ++i) dst[i] = src[i];
  } else if (bits == 16) {
    for (int64_t i = 0; i < count; ++i) {
      uint16_t v;
      std::memcpy(&v, src + 2 * i, 2);
      dst[i] = v;
    }
  } else {
    const int per_byte = 8 / bits, mask = (1 << bits) - 1;
    for (int64_t i = 0; i < count; ++i)
      dst[i] = static_cast<uint16_t>((src[i / per_byte] >> (8 - bits * (1 + i % per_byte))) & mask);
  }
}

std::string Fail(TiffSource* s, const std::string& what) {
  return s->message[0] ? what + ": " + s->message : what;
}

}  // namespace

ImageReadResult DecodeTiff(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o) {
  TiffSource src;
  src.data = bytes.data();
  src.size = bytes.size();
  std::unique_ptr<TIFFOpenOptions, OptionsFree> opts(TIFFOpenOptionsAlloc());
  if (!opts) return Failure(name + ": cannot decode TIFF: out of memory");
  TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), TiffError, &src);
  TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), TiffWarning, &src);
  // No buffer libtiff needs (a strip, a tile, the directory's arrays) is larger than the whole image
  // at 16-bit RGBA.
  TIFFOpenOptionsSetMaxSingleMemAlloc(opts.get(), static_cast<tmsize_t>(std::min<int64_t>(
                                                      o.max_pixels * 8 + kExpansionSlack, int64_t{1} << 40)));
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFClientOpenExt(name.c_str(), "r", &src, TiffRead, TiffWrite, TiffSeek,
                                                          TiffClose, TiffSize, TiffMap, TiffUnmap, opts.get()));
  if (!tif) return Failure(name + ": " + Fail(&src, "cannot decode TIFF"));
  TIFF* t = tif.get();
  uint32_t w = 0, h = 0;
  uint16_t spp = 1, bits = 1, photometric = PHOTOMETRIC_MINISBLACK, planar = PLANARCONFIG_CONTIG,
           compression = COMPRESSION_NONE, format = SAMPLEFORMAT_UINT;
  if (!TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &w) || !TIFFGetField(t, TIFFTAG_IMAGELENGTH, &h))
    return Failure(name + ": " + Fail(&src, "TIFF without image width or length"));
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(t, TIFFTAG_COMPRESSION, &compression);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &format);
  if (!TIFFGetField(t, TIFFTAG_PHOTOMETRIC, &photometric))
    photometric = spp >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK;
  const std::string size_why =
      CheckDeclaredSize(w, h, (static_cast<__int128>(w) * spp * bits + 7) / 8 * h, static_cast<int64_t>(bytes.size()),
                        compression != COMPRESSION_NONE, o);
  if (!size_why.empty()) return Failure(name + ": cannot decode TIFF: " + size_why);
  if (format != SAMPLEFORMAT_UINT)
    return Failure(name + ": unsupported TIFF sample format " + std::to_string(format) + " (unsigned integers only)");

  if (photometric == PHOTOMETRIC_YCBCR && compression == COMPRESSION_JPEG) {
    TIFFSetField(t, TIFFTAG_JPEGCOLORMODE, JPEGCOLORMODE_RGB);  // libjpeg converts to RGB
    photometric = PHOTOMETRIC_RGB;
  }
  const bool gray = photometric == PHOTOMETRIC_MINISBLACK || photometric == PHOTOMETRIC_MINISWHITE;
  const bool rgb = photometric == PHOTOMETRIC_RGB, palette = photometric == PHOTOMETRIC_PALETTE;
  const bool bits_ok = bits == 8 || bits == 16 || ((gray || palette) && (bits == 1 || bits == 2 || bits == 4));
  const int colour_samples = rgb ? 3 : 1;
  ImageReadResult r;
  if (!(gray || rgb || palette) || !bits_ok || spp < colour_samples || (palette && bits == 16)) {
    // Other layouts (subsampled YCbCr, CIELab, CMYK...) through libtiff's 8-bit RGBA path.
    if (bits > 8) return Failure(name + ": unsupported TIFF layout (photometric " + std::to_string(photometric) +
                                 ", " + std::to_string(spp) + " x " + std::to_string(bits) + "-bit samples)");
    std::vector<uint32_t> rgba(static_cast<size_t>(w) * h);
    if (!TIFFReadRGBAImageOriented(t, w, h, rgba.data(), ORIENTATION_TOPLEFT, 0))
      return Failure(name + ": " + Fail(&src, "cannot decode TIFF"));
    r.image = GrayImage(static_cast<int>(w), static_cast<int>(h), 255);
    for (size_t i = 0; i < rgba.size(); ++i)
      r.image.pixels[i] = RgbToGray(TIFFGetR(rgba[i]), TIFFGetG(rgba[i]), TIFFGetB(rgba[i]));
    r.status = Status::kOk;
    return r;
  }

  // Samples of the colour channels (extra samples such as alpha are read and dropped), w x h x spp.
  std::vector<uint16_t> samples(static_cast<size_t>(w) * h * spp);
  const bool separate = planar == PLANARCONFIG_SEPARATE && spp > 1;
  const int planes = separate ? spp : 1, per_px = separate ? 1 : spp;
  // Copies `rows` rows of `cols` pixels (at x0, y0 of plane p) from a decoded strip or tile whose
  // rows hold `stride_px` pixels.
  std::vector<uint16_t> unpacked;
  auto store = [&](const uint8_t* buf, int64_t rows, int64_t cols, int64_t stride_px, int64_t x0, int64_t y0,
                   int p) {
    const int64_t row_bytes = (stride_px * per_px * bits + 7) / 8;
    unpacked.resize(static_cast<size_t>(stride_px * per_px));
    for (int64_t y = 0; y < rows; ++y) {
      Unpack(buf + y * row_bytes, stride_px * per_px, bits, unpacked.data());
      uint16_t* dst = samples.data() + ((y0 + y) * w + x0) * spp;
      if (separate) {
        for (int64_t x = 0; x < cols; ++x) dst[x * spp + p] = unpacked[x];
      } else {
        std::copy(unpacked.begin(), unpacked.begin() + cols * spp, dst);
      }
    }
  };
  if (TIFFIsTiled(t)) {
    uint32_t tw = 0, th = 0;
    TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(t, TIFFTAG_TILELENGTH, &th);
    const tmsize_t tile_size = TIFFTileSize(t);
    if (tw == 0 || th == 0 || tile_size <= 0 || (static_cast<int64_t>(tw) * per_px * bits + 7) / 8 * th > tile_size)
      return Failure(name + ": " + Fail(&src, "invalid TIFF tile size"));
    std::vector<uint8_t> buf(static_cast<size_t>(tile_size));
    for (int p = 0; p < planes; ++p)
      for (uint32_t y = 0; y < h; y += th)
        for (uint32_t x = 0; x < w; x += tw) {
          if (TIFFReadTile(t, buf.data(), x, y, 0, static_cast<uint16_t>(p)) < 0)
            return Failure(name + ": " + Fail(&src, "cannot decode TIFF tile"));
          store(buf.data(), std::min<int64_t>(th, h - y), std::min<int64_t>(tw, w - x), tw, x, y, p);
        }
  } else {
    uint32_t rps = h;
    TIFFGetFieldDefaulted(t, TIFFTAG_ROWSPERSTRIP, &rps);
    rps = std::clamp<uint32_t>(rps, 1, h);
    const tmsize_t strip_size = TIFFStripSize(t);
    if (strip_size <= 0 || (static_cast<int64_t>(w) * per_px * bits + 7) / 8 * rps > strip_size)
      return Failure(name + ": " + Fail(&src, "invalid TIFF strip size"));
    std::vector<uint8_t> buf(static_cast<size_t>(strip_size));
    for (int p = 0; p < planes; ++p)
      for (uint32_t y = 0; y < h; y += rps) {
        const uint32_t strip = TIFFComputeStrip(t, y, static_cast<uint16_t>(p));
        const int64_t rows = std::min<int64_t>(rps, h - y);
        const tmsize_t need = static_cast<tmsize_t>((static_cast<int64_t>(w) * per_px * bits + 7) / 8 * rows);
        if (TIFFReadEncodedStrip(t, strip, buf.data(), need) < need)
          return Failure(name + ": " + Fail(&src, "truncated or corrupt TIFF strip " + std::to_string(strip)));
        store(buf.data(), rows, w, w, 0, y, p);
      }
  }

  const int max_value = bits == 16 ? 65535 : 255;
  r.image = GrayImage(static_cast<int>(w), static_cast<int>(h), max_value);
  const size_t n = static_cast<size_t>(w) * h;
  if (palette) {
    uint16_t *cr = nullptr, *cg = nullptr, *cb = nullptr;
    if (!TIFFGetField(t, TIFFTAG_COLORMAP, &cr, &cg, &cb))
      return Failure(name + ": palette TIFF without a colour map");
    for (size_t i = 0; i < n; ++i) {
      const uint16_t k = samples[i * spp];  // < 2^bits, the colour map's length
      r.image.pixels[i] = RgbToGray(cr[k] >> 8, cg[k] >> 8, cb[k] >> 8);
    }
  } else if (rgb) {
    for (size_t i = 0; i < n; ++i)
      r.image.pixels[i] = RgbToGray(samples[i * spp], samples[i * spp + 1], samples[i * spp + 2]);
  } else {
    const uint32_t top = (1u << bits) - 1;  // 1, 3, 15, 255 or 65535
    for (size_t i = 0; i < n; ++i) {
      uint32_t v = samples[i * spp];
      if (photometric == PHOTOMETRIC_MINISWHITE) v = top - v;
      r.image.pixels[i] = static_cast<uint16_t>(bits < 8 ? (v * 255 + top / 2) / top : v);
    }
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand::image_io_internal
