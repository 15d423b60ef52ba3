// BMP and Netpbm (PGM/PPM) readers of our own: both formats are a short fixed header followed by
// uncompressed samples, so a reader is a few dozen lines with every size checked against the file
// before allocation; a library for them (libnetpbm, or an image library covering everything) would
// add a dependency for less control over the limits (docs/image.md).
#include <bit>
#include <cctype>
#include <cstdio>
#include <cstring>

#include "image_io_internal.h"

namespace eyeinhand::image_io_internal {
namespace {

uint32_t Le32(const uint8_t* p) { return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<uint32_t>(p[3]) << 24); }
uint16_t Le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

// Extracts a BI_BITFIELDS channel scaled to 0..255.
struct Channel {
  uint32_t mask = 0;
  int shift = 0, bits = 0;
  explicit Channel(uint32_t m) : mask(m) {
    if (!m) return;
    while (!((m >> shift) & 1)) ++shift;
    while (shift + bits < 32 && ((m >> (shift + bits)) & 1)) ++bits;
  }
  uint32_t operator()(uint32_t px) const {
    if (!mask) return 0;
    const uint32_t v = (px & mask) >> shift, top = (bits >= 32 ? 0xffffffffu : (1u << bits) - 1);
    return bits == 8 ? v : static_cast<uint32_t>((static_cast<uint64_t>(v) * 255 + top / 2) / top);
  }
};

}  // namespace

ImageReadResult DecodeBmp(std::span<const uint8_t> b, const std::string& name, const ImageReadOptions& o) {
  const std::string what = name + ": cannot decode BMP: ";
  if (b.size() < 26) return Failure(what + "truncated header");
  const uint32_t data_offset = Le32(&b[10]), dib = Le32(&b[14]);
  int64_t w = 0, h = 0;
  int bpp = 0;
  uint32_t compression = 0, colours_used = 0;
  size_t palette_entry = 4;
  if (dib == 12) {  // OS/2 BITMAPCOREHEADER
    w = Le16(&b[18]);
    h = Le16(&b[20]);
    bpp = Le16(&b[24]);
    palette_entry = 3;
  } else if (dib >= 40 && dib <= 124) {
    if (b.size() < 14 + size_t{40}) return Failure(what + "truncated header");
    w = static_cast<int32_t>(Le32(&b[18]));
    h = static_cast<int32_t>(Le32(&b[22]));
    bpp = Le16(&b[28]);
    compression = Le32(&b[30]);
    colours_used = Le32(&b[46]);
  } else {
    return Failure(what + "unsupported header size " + std::to_string(dib));
  }
  const bool top_down = h < 0;
  if (top_down) h = -h;
  if (bpp != 1 && bpp != 4 && bpp != 8 && bpp != 16 && bpp != 24 && bpp != 32)
    return Failure(what + "unsupported bit depth " + std::to_string(bpp));
  // 0 BI_RGB, 3 BI_BITFIELDS; RLE and embedded JPEG/PNG are not supported.
  if (compression != 0 && !(compression == 3 && (bpp == 16 || bpp == 32)))
    return Failure(what + "unsupported compression " + std::to_string(compression) + " (uncompressed only)");
  if (w < 1 || h < 1) return Failure(what + "invalid image size " + std::to_string(w) + "x" + std::to_string(h));
  const int64_t stride = (w * bpp + 31) / 32 * 4;
  if (data_offset > b.size()) return Failure(what + "pixel data offset beyond the end of the file");
  const std::string why =
      CheckDeclaredSize(w, h, static_cast<__int128>(stride) * h, static_cast<int64_t>(b.size() - data_offset), false, o);
  if (!why.empty()) return Failure(what + why);

  // Palette (bpp <= 8) as gray levels; bit fields (16/32-bit) as channel masks.
  uint16_t palette[256] = {0};
  if (bpp <= 8) {
    const size_t entries = colours_used ? colours_used : (size_t{1} << bpp);
    const size_t start = 14 + dib;
    if (entries > (size_t{1} << bpp) || start + entries * palette_entry > data_offset)
      return Failure(what + "invalid colour table");
    for (size_t i = 0; i < entries; ++i) {
      const uint8_t* e = &b[start + i * palette_entry];  // blue, green, red
      palette[i] = RgbToGray(e[2], e[1], e[0]);
    }
  }
  uint32_t masks[3] = {bpp == 16 ? 0x7c00u : 0xff0000u, bpp == 16 ? 0x03e0u : 0xff00u, bpp == 16 ? 0x001fu : 0xffu};
  if (compression == 3) {
    const size_t at = dib >= 52 ? 14 + 40 : 14 + dib;  // inside a V2+ header, else after the 40-byte one
    if (at + 12 > b.size()) return Failure(what + "truncated bit field masks");
    for (int k = 0; k < 3; ++k) {
      masks[k] = Le32(&b[at + 4 * k]);
      // One run of set bits (the format's rule): bits of another run would scale past 255.
      const uint32_t run = masks[k] ? masks[k] >> std::countr_zero(masks[k]) : 0;
      if (run & (run + 1)) {
        char hex[16];
        std::snprintf(hex, sizeof hex, "0x%08x", masks[k]);
        return Failure(what + "bit field mask " + hex + " is not one contiguous run of bits");
      }
    }
  }
  const Channel red(masks[0]), green(masks[1]), blue(masks[2]);

  ImageReadResult r;
  r.image = GrayImage(static_cast<int>(w), static_cast<int>(h), 255);
  for (int64_t y = 0; y < h; ++y) {
    const uint8_t* row = b.data() + data_offset + (top_down ? y : h - 1 - y) * stride;
    uint16_t* dst = r.image.Row(static_cast<int>(y));
    for (int64_t x = 0; x < w; ++x) {
      switch (bpp) {
        case 1: dst[x] = palette[(row[x / 8] >> (7 - x % 8)) & 1]; break;
        case 4: dst[x] = palette[(row[x / 2] >> (x % 2 ? 0 : 4)) & 15]; break;
        case 8: dst[x] = palette[row[x]]; break;
        case 24: dst[x] = RgbToGray(row[3 * x + 2], row[3 * x + 1], row[3 * x]); break;
        default: {
          const uint32_t px = bpp == 16 ? Le16(row + 2 * x) : Le32(row + 4 * x);
          dst[x] = RgbToGray(red(px), green(px), blue(px));
        }
      }
    }
  }
  r.status = Status::kOk;
  return r;
}

namespace {

// Reads the next header integer, skipping whitespace and '#' comments.
bool NextInt(std::span<const uint8_t> b, size_t* pos, long* value) {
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

}  // namespace

ImageReadResult DecodeNetpbm(std::span<const uint8_t> b, const std::string& name, const ImageReadOptions& o) {
  const char type = static_cast<char>(b[1]);
  if (type != '2' && type != '3' && type != '5' && type != '6')
    return Failure(name + ": unsupported Netpbm type P" + std::string(1, type) +
                   " (only PGM P2/P5 and PPM P3/P6)");
  const bool ascii = type == '2' || type == '3';
  const int channels = type == '3' || type == '6' ? 3 : 1;
  const std::string kind = channels == 3 ? "PPM" : "PGM";
  size_t pos = 2;
  long w = 0, h = 0, maxval = 0;
  if (!NextInt(b, &pos, &w) || !NextInt(b, &pos, &h) || !NextInt(b, &pos, &maxval))
    return Failure(name + ": malformed " + kind + " header (width, height, maxval)");
  if (maxval < 1 || maxval > 65535)
    return Failure(name + ": unsupported " + kind + " maxval " + std::to_string(maxval) + " (1..65535)");
  const __int128 samples = static_cast<__int128>(w) * h * channels;
  const size_t bps = maxval > 255 ? 2 : 1;
  if (!ascii) {
    if (pos >= b.size() || !std::isspace(b[pos]))
      return Failure(name + ": malformed " + kind + " header (no whitespace before data)");
    ++pos;
  }
  // Binary: bps bytes a sample; ASCII: at least 2 (a separator and a digit).
  const __int128 need = ascii ? 2 * samples : samples * static_cast<__int128>(bps);
  std::string why = CheckDeclaredSize(w, h, need, static_cast<int64_t>(b.size() - pos), false, o);
  if (!why.empty()) {
    if (why.rfind("truncated", 0) == 0)
      why = "truncated " + kind + " (" + std::to_string(b.size() - pos) + " data bytes, " +
            std::to_string(static_cast<int64_t>(need)) + (ascii ? " at least" : "") + " expected)";  // within the pixel limit
    return Failure(name + ": " + why);
  }
  ImageReadResult r;
  r.image = GrayImage(static_cast<int>(w), static_cast<int>(h), static_cast<int>(maxval));
  const size_t n = static_cast<size_t>(w) * h;
  uint16_t rgb[3] = {0, 0, 0};
  const uint8_t* d = b.data() + pos;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < channels; ++c) {
      const size_t k = i * channels + c;
      long v = 0;
      if (ascii) {
        if (!NextInt(b, &pos, &v))
          return Failure(name + ": truncated or malformed ASCII " + kind + " at sample " + std::to_string(k));
      } else {
        v = bps == 2 ? (d[2 * k] << 8) | d[2 * k + 1] : d[k];
      }
      if (v > maxval) return Failure(name + ": " + kind + " sample " + std::to_string(k) + " exceeds maxval");
      rgb[c] = static_cast<uint16_t>(v);
    }
    r.image.pixels[i] = channels == 3 ? RgbToGray(rgb[0], rgb[1], rgb[2]) : rgb[0];
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand::image_io_internal
