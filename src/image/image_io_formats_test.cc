// Every input format and bit depth against known pixel values, the colour weights, the real image
// sets of ../shared/data against OpenCV's reading of them, and the size limits ("bombs", truncated
// files with huge headers, devices).
#include <gtest/gtest.h>
#include <png.h>
#include <tiffio.h>
#include <unistd.h>

#include <cstdio>
#include <jpeglib.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <numeric>

#include "eyeinhand/image/image_io.h"

// The largest single operator-new request while `g_track` is set: the decoders must not allocate
// an image-sized buffer for a header they refuse.
static std::atomic<bool> g_track{false};
static std::atomic<size_t> g_largest{0};
void* operator new(size_t n) {
  if (g_track.load(std::memory_order_relaxed) && n > g_largest.load(std::memory_order_relaxed)) g_largest = n;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;

std::span<const uint8_t> Bytes(const std::string& s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }

// BT.601 luma in floating point: the reference the fixed-point conversion must match. OpenCV's
// 14-bit weights differ from 0.299/0.587/0.114 by < 2e-5 each, so the rounded result is within
// 0.5 + 4e-5 * max of this value.
double Luma(double r, double g, double b) { return 0.299 * r + 0.587 * g + 0.114 * b; }

// Colour test pattern: 16 x 16 blocks (whole JPEG MCUs) of flat colours, saturated and mixed.
struct Rgb {
  int r, g, b;
};
const std::vector<Rgb> kColours = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}, {0, 0, 0},
                                   {200, 120, 40}, {17, 99, 230}, {128, 128, 128}};

std::vector<uint16_t> BlockRgb(int w, int h, int scale) {
  std::vector<uint16_t> rgb(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Rgb& c = kColours[((y / 16) * (w / 16) + x / 16) % kColours.size()];
      uint16_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
      p[0] = static_cast<uint16_t>(c.r * scale);
      p[1] = static_cast<uint16_t>(c.g * scale);
      p[2] = static_cast<uint16_t>(c.b * scale);
    }
  return rgb;
}

// Expects every pixel to be the BT.601 luma of the pattern within `tol`.
void ExpectLuma(const GrayImage& img, const std::vector<uint16_t>& rgb, double tol, const std::string& what) {
  double worst = 0;
  for (size_t i = 0; i < img.pixels.size(); ++i)
    worst = std::max(worst, std::abs(img.pixels[i] - Luma(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2])));
  EXPECT_LE(worst, tol) << what;
}

// ---------------------------------------------------------------- writers made with the libraries
png_structp PngWriterTo(std::string* out) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_set_write_fn(
      png, out,
      [](png_structp p, png_bytep d, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(d), n);
      },
      nullptr);
  return png;
}

std::string PngBytes(int w, int h, int colour_type, int depth, const std::vector<uint16_t>& samples,
                     bool interlaced = false) {
  std::string out;
  png_structp png = PngWriterTo(&out);
  png_infop info = png_create_info_struct(png);
  png_set_IHDR(png, info, w, h, depth, colour_type, interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  const int channels = colour_type == PNG_COLOR_TYPE_RGB ? 3 : colour_type == PNG_COLOR_TYPE_RGB_ALPHA ? 4 : 1;
  const size_t stride = static_cast<size_t>(w) * channels * (depth / 8);
  std::vector<uint8_t> raw(stride * h);
  for (size_t i = 0; i < static_cast<size_t>(w) * h * channels; ++i) {
    if (depth == 16) {
      raw[2 * i] = static_cast<uint8_t>(samples[i] >> 8);
      raw[2 * i + 1] = static_cast<uint8_t>(samples[i]);
    } else {
      raw[i] = static_cast<uint8_t>(samples[i]);
    }
  }
  std::vector<png_bytep> rows(h);
  for (int y = 0; y < h; ++y) rows[y] = raw.data() + stride * y;
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

std::string JpegBytes(int w, int h, int components, const std::vector<uint16_t>& samples, bool progressive,
                      int quality) {
  jpeg_compress_struct c;
  jpeg_error_mgr err;
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&c, &buf, &size);
  c.image_width = w;
  c.image_height = h;
  c.input_components = components;
  c.in_color_space = components == 3 ? JCS_RGB : JCS_GRAYSCALE;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, quality, TRUE);
  if (components == 3)  // 4:4:4, no chroma subsampling
    for (int k = 0; k < 3; ++k) c.comp_info[k].h_samp_factor = c.comp_info[k].v_samp_factor = 1;
  if (progressive) jpeg_simple_progression(&c);
  jpeg_start_compress(&c, TRUE);
  std::vector<uint8_t> row(static_cast<size_t>(w) * components);
  while (c.next_scanline < c.image_height) {
    for (size_t i = 0; i < row.size(); ++i) row[i] = static_cast<uint8_t>(samples[c.next_scanline * row.size() + i]);
    JSAMPROW p = row.data();
    jpeg_write_scanlines(&c, &p, 1);
  }
  jpeg_finish_compress(&c);
  std::string out(reinterpret_cast<char*>(buf), size);
  jpeg_destroy_compress(&c);
  std::free(buf);
  return out;
}

struct TiffSpec {
  int spp = 1, bits = 8;
  uint16_t photometric = PHOTOMETRIC_MINISBLACK, compression = COMPRESSION_NONE;
  bool tiled = false, separate = false;
  int rows_per_strip = 5;
};

std::string TiffBytes(int w, int h, const TiffSpec& s, const std::vector<uint16_t>& samples) {
  const fs::path path = fs::temp_directory_path() / ("eyeinhand_tiff_" + std::to_string(::getpid()) + ".tif");
  TIFF* t = TIFFOpen(path.c_str(), "w");
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, w);
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, h);
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, s.spp);
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, s.bits);
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC, s.photometric);
  TIFFSetField(t, TIFFTAG_COMPRESSION, s.compression);
  TIFFSetField(t, TIFFTAG_PLANARCONFIG, s.separate ? PLANARCONFIG_SEPARATE : PLANARCONFIG_CONTIG);
  if (s.compression == COMPRESSION_JPEG) TIFFSetField(t, TIFFTAG_JPEGQUALITY, 100);
  if (s.photometric == PHOTOMETRIC_YCBCR) TIFFSetField(t, TIFFTAG_JPEGCOLORMODE, JPEGCOLORMODE_RGB);
  if (s.spp == 4) {
    const uint16_t extra = EXTRASAMPLE_UNASSALPHA;
    TIFFSetField(t, TIFFTAG_EXTRASAMPLES, 1, &extra);
  }
  const int planes = s.separate ? s.spp : 1, per_px = s.separate ? 1 : s.spp, bps = s.bits / 8;
  auto fill = [&](uint8_t* dst, int x0, int y0, int cols, int rows, int stride_px, int p) {
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x)
        for (int k = 0; k < per_px; ++k) {
          const uint16_t v = (y0 + y < h && x0 + x < w)
                                 ? samples[(static_cast<size_t>(y0 + y) * w + x0 + x) * s.spp + (s.separate ? p : k)]
                                 : 0;
          uint8_t* q = dst + ((static_cast<size_t>(y) * stride_px + x) * per_px + k) * bps;
          if (bps == 2) std::memcpy(q, &v, 2);
          else *q = static_cast<uint8_t>(v);
        }
  };
  if (s.tiled) {
    TIFFSetField(t, TIFFTAG_TILEWIDTH, 16);
    TIFFSetField(t, TIFFTAG_TILELENGTH, 16);
    std::vector<uint8_t> tile(TIFFTileSize(t));
    for (int p = 0; p < planes; ++p)
      for (int y = 0; y < h; y += 16)
        for (int x = 0; x < w; x += 16) {
          fill(tile.data(), x, y, 16, 16, 16, p);
          TIFFWriteTile(t, tile.data(), x, y, 0, static_cast<uint16_t>(p));
        }
  } else {
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, s.rows_per_strip);
    std::vector<uint8_t> strip(static_cast<size_t>(w) * per_px * bps * s.rows_per_strip);
    for (int p = 0; p < planes; ++p)
      for (int y = 0; y < h; y += s.rows_per_strip) {
        const int rows = std::min(s.rows_per_strip, h - y);
        fill(strip.data(), 0, y, w, rows, w, p);
        TIFFWriteEncodedStrip(t, TIFFComputeStrip(t, y, static_cast<uint16_t>(p)), strip.data(),
                              static_cast<tmsize_t>(w) * per_px * bps * rows);
      }
  }
  TIFFClose(t);
  std::ifstream in(path, std::ios::binary);
  std::string out((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(path);
  return out;
}

void Put16(std::string& s, uint32_t v) { s.append({static_cast<char>(v), static_cast<char>(v >> 8)}); }
void Put32(std::string& s, uint32_t v) { Put16(s, v & 0xffff), Put16(s, v >> 16); }

// A BMP written by hand (the format is a fixed header and rows padded to 4 bytes).
std::string BmpBytes(int w, int h, int bpp, const std::vector<uint16_t>& rgb, bool top_down) {
  const int stride = (w * bpp + 31) / 32 * 4;
  const int palette = bpp == 8 ? 256 * 4 : 0;
  std::string s = "BM";
  Put32(s, 54 + palette + stride * h);
  Put32(s, 0);
  Put32(s, 54 + palette);
  Put32(s, 40);
  Put32(s, w);
  Put32(s, top_down ? static_cast<uint32_t>(-h) : h);
  Put16(s, 1);
  Put16(s, bpp);
  for (int i = 0; i < 6; ++i) Put32(s, 0);
  if (bpp == 8)  // palette entry k = (blue k, green 255 - k, red k / 2)
    for (int k = 0; k < 256; ++k) s.append({static_cast<char>(k), static_cast<char>(255 - k), static_cast<char>(k / 2), 0});
  for (int r = 0; r < h; ++r) {
    const int y = top_down ? r : h - 1 - r;
    std::string row;
    for (int x = 0; x < w; ++x) {
      const uint16_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
      if (bpp == 8) row.push_back(static_cast<char>(p[0]));  // index = the red sample
      else row.append({static_cast<char>(p[2]), static_cast<char>(p[1]), static_cast<char>(p[0])});
      if (bpp == 32) row.push_back('\x7f');
    }
    row.resize(stride, '\0');
    s += row;
  }
  return s;
}

// ---------------------------------------------------------------- formats and depths
TEST(ImageFormats, ColourPngUsesBt601Weights) {
  for (int depth : {8, 16}) {
    const int scale = depth == 16 ? 257 : 1, max = depth == 16 ? 65535 : 255;
    const std::vector<uint16_t> rgb = BlockRgb(64, 32, scale);
    const ImageReadResult r = DecodeImage(Bytes(PngBytes(64, 32, PNG_COLOR_TYPE_RGB, depth, rgb)), "rgb.png");
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_EQ(r.image.max_value, max);
    ExpectLuma(r.image, rgb, 0.5 + 4e-5 * max, "png depth " + std::to_string(depth));
    // RGBA: alpha dropped, same gray.
    std::vector<uint16_t> rgba;
    for (size_t i = 0; i < rgb.size() / 3; ++i) rgba.insert(rgba.end(), {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 7});
    const ImageReadResult a = DecodeImage(Bytes(PngBytes(64, 32, PNG_COLOR_TYPE_RGB_ALPHA, depth, rgba)), "rgba.png");
    ASSERT_TRUE(a.IsUsable()) << a.message;
    EXPECT_EQ(a.image.pixels, r.image.pixels);
  }
  // Interlaced 8-bit gray: the same samples as written.
  std::vector<uint16_t> gray(40 * 30);
  for (size_t i = 0; i < gray.size(); ++i) gray[i] = static_cast<uint16_t>((i * 7) % 256);
  const ImageReadResult g = DecodeImage(Bytes(PngBytes(40, 30, PNG_COLOR_TYPE_GRAY, 8, gray, true)));
  ASSERT_TRUE(g.IsUsable()) << g.message;
  EXPECT_EQ(g.image.pixels, gray);
}

TEST(ImageFormats, JpegGrayAndColourBaselineAndProgressive) {
  const int w = 64, h = 48;
  const std::vector<uint16_t> rgb = BlockRgb(w, h, 1);
  std::vector<uint16_t> ramp(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) ramp[static_cast<size_t>(y) * w + x] = static_cast<uint16_t>(40 + 2 * x + y);
  for (bool progressive : {false, true}) {
    const std::string kind = progressive ? "progressive" : "baseline";
    // Colour, flat 16 x 16 blocks at quality 100 (quantiser steps 1): each block decodes to its
    // luma; the encoder's RGB->YCbCr rounding and the decoder's give +-1 level.
    const ImageReadResult c = DecodeImage(Bytes(JpegBytes(w, h, 3, rgb, progressive, 100)), "c.jpg");
    ASSERT_TRUE(c.IsUsable()) << c.message;
    EXPECT_EQ(c.image.width, w);
    EXPECT_EQ(c.image.height, h);
    EXPECT_EQ(c.image.max_value, 255);
    ExpectLuma(c.image, rgb, 1.5, "colour " + kind);
    // Gray ramp at quality 100: the 8x8 DCT of a linear ramp rounds to within 1 level.
    const ImageReadResult g = DecodeImage(Bytes(JpegBytes(w, h, 1, ramp, progressive, 100)), "g.jpg");
    ASSERT_TRUE(g.IsUsable()) << g.message;
    int worst = 0;
    for (size_t i = 0; i < ramp.size(); ++i) worst = std::max(worst, std::abs(g.image.pixels[i] - ramp[i]));
    EXPECT_LE(worst, 1) << kind;
  }
}

TEST(ImageFormats, TiffDepthsCompressionsAndLayouts) {
  const int w = 40, h = 23;  // not a multiple of the 16 x 16 tiles or the 5-row strips
  for (int bits : {8, 16}) {
    const int scale = bits == 16 ? 257 : 1, max = bits == 16 ? 65535 : 255;
    std::vector<uint16_t> gray(static_cast<size_t>(w) * h);
    for (size_t i = 0; i < gray.size(); ++i) gray[i] = static_cast<uint16_t>(((i * 37) % 256) * scale + (i % scale));
    const std::vector<uint16_t> rgb = BlockRgb(w, h, scale);
    std::vector<uint16_t> rgba;
    for (size_t i = 0; i < rgb.size() / 3; ++i) rgba.insert(rgba.end(), {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 9});
    for (uint16_t comp : {COMPRESSION_NONE, COMPRESSION_LZW, COMPRESSION_ADOBE_DEFLATE, COMPRESSION_PACKBITS}) {
      for (bool tiled : {false, true}) {
        const std::string what = std::to_string(bits) + "-bit compression " + std::to_string(comp) + (tiled ? " tiled" : "");
        TiffSpec s;
        s.bits = bits;
        s.compression = comp;
        s.tiled = tiled;
        const ImageReadResult g = DecodeImage(Bytes(TiffBytes(w, h, s, gray)), "g.tif");
        ASSERT_TRUE(g.IsUsable()) << what << ": " << g.message;
        EXPECT_EQ(g.image.max_value, max) << what;
        EXPECT_EQ(g.image.pixels, gray) << what;
        s.photometric = PHOTOMETRIC_MINISWHITE;
        const ImageReadResult inv = DecodeImage(Bytes(TiffBytes(w, h, s, gray)), "w.tif");
        ASSERT_TRUE(inv.IsUsable()) << what << ": " << inv.message;
        for (size_t i = 0; i < gray.size(); i += 97) EXPECT_EQ(inv.image.pixels[i], max - gray[i]) << what;
        s.photometric = PHOTOMETRIC_RGB;
        s.spp = 3;
        for (bool separate : {false, true}) {
          s.separate = separate;
          const ImageReadResult c = DecodeImage(Bytes(TiffBytes(w, h, s, rgb)), "c.tif");
          ASSERT_TRUE(c.IsUsable()) << what << ": " << c.message;
          ExpectLuma(c.image, rgb, 0.5 + 4e-5 * max, what + (separate ? " planar" : " contig"));
        }
        s.separate = false;
        s.spp = 4;
        const ImageReadResult a = DecodeImage(Bytes(TiffBytes(w, h, s, rgba)), "a.tif");
        ASSERT_TRUE(a.IsUsable()) << what << ": " << a.message;
        ExpectLuma(a.image, rgb, 0.5 + 4e-5 * max, what + " rgba");
      }
    }
  }
  // JPEG-in-TIFF (YCbCr, quality 100, 16 x 16 flat blocks) and 8-bit gray JPEG-in-TIFF.
  const std::vector<uint16_t> rgb = BlockRgb(64, 32, 1);
  TiffSpec s;
  s.spp = 3;
  s.photometric = PHOTOMETRIC_YCBCR;
  s.compression = COMPRESSION_JPEG;
  s.rows_per_strip = 16;
  const ImageReadResult j = DecodeImage(Bytes(TiffBytes(64, 32, s, rgb)), "j.tif");
  ASSERT_TRUE(j.IsUsable()) << j.message;
  // Chroma subsampled 2x2 by libtiff's default: the block edges blur, the block centres do not.
  for (int by = 0; by < 2; ++by)
    for (int bx = 0; bx < 4; ++bx) {
      const size_t i = static_cast<size_t>(by * 16 + 8) * 64 + bx * 16 + 8;
      EXPECT_NEAR(j.image.pixels[i], Luma(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]), 2.5) << bx << "," << by;
    }
  std::vector<uint16_t> flat(64 * 32, 77);
  s = TiffSpec();
  s.compression = COMPRESSION_JPEG;
  s.rows_per_strip = 16;
  const ImageReadResult jg = DecodeImage(Bytes(TiffBytes(64, 32, s, flat)), "jg.tif");
  ASSERT_TRUE(jg.IsUsable()) << jg.message;
  EXPECT_EQ(jg.image.pixels, flat);
}

TEST(ImageFormats, BmpPalettedAndTrueColour) {
  const int w = 35, h = 17;  // rows padded to 4 bytes
  const std::vector<uint16_t> rgb = BlockRgb(w, h, 1);
  for (bool top_down : {false, true}) {
    for (int bpp : {24, 32}) {
      const ImageReadResult r = DecodeImage(Bytes(BmpBytes(w, h, bpp, rgb, top_down)), "c.bmp");
      ASSERT_TRUE(r.IsUsable()) << r.message;
      ExpectLuma(r.image, rgb, 0.51, std::to_string(bpp) + (top_down ? " top-down" : " bottom-up"));
    }
    const ImageReadResult p = DecodeImage(Bytes(BmpBytes(w, h, 8, rgb, top_down)), "p.bmp");
    ASSERT_TRUE(p.IsUsable()) << p.message;
    for (size_t i = 0; i < p.image.pixels.size(); ++i) {
      const int k = rgb[3 * i];  // the palette index written
      ASSERT_LE(std::abs(p.image.pixels[i] - Luma(k / 2, 255 - k, k)), 0.51) << i;
    }
  }
}

TEST(ImageFormats, PpmBinaryAndAscii) {
  for (int maxval : {255, 4095}) {
    const int scale = maxval == 255 ? 1 : 16;
    const std::vector<uint16_t> rgb = BlockRgb(32, 16, scale);
    std::string bin = "P6\n32 16\n" + std::to_string(maxval) + "\n", asc = "P3 32 16 " + std::to_string(maxval) + "\n";
    for (uint16_t v : rgb) {
      if (maxval > 255) bin.push_back(static_cast<char>(v >> 8));
      bin.push_back(static_cast<char>(v & 0xff));
      asc += std::to_string(v) + " ";
    }
    for (const std::string& file : {bin, asc}) {
      const ImageReadResult r = DecodeImage(Bytes(file), "c.ppm");
      ASSERT_TRUE(r.IsUsable()) << r.message;
      EXPECT_EQ(r.image.max_value, maxval);
      ExpectLuma(r.image, rgb, 0.5 + 4e-5 * maxval, "ppm " + std::to_string(maxval));
    }
  }
}

TEST(ImageFormats, ContentNotExtensionDecides) {
  const auto dir = fs::temp_directory_path() / ("eyeinhand_formats_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<uint16_t> gray(16 * 16, 90);
  const std::string jpeg = JpegBytes(16, 16, 1, gray, false, 90);
  const std::string path = (dir / "really_a_jpeg.png").string();
  std::ofstream(path, std::ios::binary) << jpeg;
  const ImageReadResult r = ReadImage(path);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_EQ(r.image.pixels, gray);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------- real files
// Sizes, pixel sums and pixel values as OpenCV 4.6 reads them: cv::imread(path, IMREAD_GRAYSCALE)
// (for a colour JPEG that is libjpeg's decoded luma, as ours), and for the palette PNG
// cv::cvtColor(cv::imread(path, IMREAD_COLOR), COLOR_BGR2GRAY) (imread's own gray goes through
// libpng's rgb_to_gray, which rounds differently: sum 54706930).
struct RealFile {
  const char* path;
  int width, height;
  int64_t sum;
  int p00, p100_50, plast;
};

TEST(ImageFormats, RealSetsMatchOpenCvReading) {
  const fs::path data = EYEINHAND_SHARED_DATA_DIR;
  if (!fs::exists(data / "bouguet_calib_example")) GTEST_SKIP() << "no " << data;
  const RealFile files[] = {
      {"bouguet_stereo_subset_nking/left01.jpg", 640, 480, 35807292, 0, 97, 0},           // baseline gray JPEG
      {"visp_intrinsic_chessboard/chessboard-05.jpg", 640, 480, 39874729, 0, 101, 0},   // baseline gray JPEG
      {"visp_intrinsic_circles/circles-01.jpg", 320, 240, 10497493, 157, 183, 115},     // gray JPEG
      {"bailus_tsai_3d_stereo/3D_L0933_square.JPG", 3000, 3000, 1305751786, 255, 255, 255},  // progressive colour
      {"bouguet_calib_example/Image1.tif", 640, 480, 43885937, 58, 196, 127},           // uncompressed TIFF
      {"bouguet_calib_example/Image10.tif", 640, 480, 37583877, 50, 68, 84},
      {"visp_handeye_eye_in_hand_franka/franka_image-1.png", 640, 480, 38289535, 153, 188, 124},
      {"zhang1998_imagingbook/CalibIm1.png", 640, 480, 54820586, 101, 47, 67},          // palette PNG
  };
  for (const RealFile& f : files) {
    const ImageReadResult r = ReadImage((data / f.path).string());
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_EQ(r.image.width, f.width) << f.path;
    EXPECT_EQ(r.image.height, f.height) << f.path;
    EXPECT_EQ(r.image.max_value, 255) << f.path;
    EXPECT_EQ(std::accumulate(r.image.pixels.begin(), r.image.pixels.end(), int64_t{0}), f.sum) << f.path;
    EXPECT_EQ(r.image(0, 0), f.p00) << f.path;
    EXPECT_EQ(r.image(100, 50), f.p100_50) << f.path;
    EXPECT_EQ(r.image(f.width - 1, f.height - 1), f.plast) << f.path;
  }
}

// ---------------------------------------------------------------- limits, bombs, corrupt files
std::string PatchJpegSize(std::string jpeg, int w, int h) {
  for (size_t i = 2; i + 9 < jpeg.size(); ++i)
    if (static_cast<uint8_t>(jpeg[i]) == 0xff && (static_cast<uint8_t>(jpeg[i + 1]) & 0xfe) == 0xc0) {  // SOF0/1
      jpeg[i + 5] = static_cast<char>(h >> 8), jpeg[i + 6] = static_cast<char>(h);
      jpeg[i + 7] = static_cast<char>(w >> 8), jpeg[i + 8] = static_cast<char>(w);
      return jpeg;
    }
  return "";
}

// A little-endian TIFF of one IFD: w x h 8-bit gray, one strip of `data` at offset 8.
std::string TiffHeader(uint32_t w, uint32_t h, uint16_t compression, const std::string& data) {
  std::string s = "II";
  Put16(s, 42);
  Put32(s, 8 + static_cast<uint32_t>(data.size()));
  s += data;
  const uint16_t n = 8;
  Put16(s, n);
  auto entry = [&](uint16_t tag, uint16_t type, uint32_t value) {
    Put16(s, tag), Put16(s, type), Put32(s, 1), Put32(s, value);
  };
  entry(256, 4, w);
  entry(257, 4, h);
  entry(258, 3, 8);
  entry(259, 3, compression);
  entry(262, 3, 1);
  entry(273, 4, 8);
  entry(278, 4, h);
  entry(279, 4, static_cast<uint32_t>(data.size()));
  Put32(s, 0);
  return s;
}

std::string PngHeaderOnly(uint32_t w, uint32_t h) {
  std::string out;
  png_structp png = PngWriterTo(&out);
  png_infop info = png_create_info_struct(png);
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);  // signature + IHDR, no image data
  png_destroy_write_struct(&png, &info);
  return out;
}

// Signature + an IHDR chunk written byte by byte (libpng refuses to write sizes past 2^31 - 1);
// the CRC is not checked before the size.
std::string PngIhdrOnly(uint32_t w, uint32_t h, int bits, int colour) {
  std::string s("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  for (uint32_t v : {w, h})
    for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  s += std::string{static_cast<char>(bits), static_cast<char>(colour), 0, 0, 0};
  s += std::string(4, '\0');  // CRC
  return s;
}

TEST(ImageFormats, BombsAndHugeHeadersAreRefusedBeforeAllocation) {
  const std::string jpeg16 = JpegBytes(16, 16, 1, std::vector<uint16_t>(256, 50), false, 90);
  struct Case {
    std::string name, bytes, expect;
  };
  const std::vector<Case> cases = {
      {"bomb.png", PngHeaderOnly(32768, 32768), "image size 32768x32768 exceeds the limit of 67108864 pixels"},
      // The largest IHDR a PNG can declare, 16-bit RGBA: the data size overflows 64 bits.
      {"max.png", PngIhdrOnly(0xffffffffu, 0xffffffffu, 16, 6), "image size 4294967295x4294967295 exceeds the limit"},
      {"bomb.jpg", PatchJpegSize(jpeg16, 32768, 32768), "image size 32768x32768 exceeds the limit"},
      {"bomb.tif", TiffHeader(32768, 32768, 1, "abcd"), "image size 32768x32768 exceeds the limit"},
      {"bomb.pgm", "P5\n32768 32768\n255\n" + std::string(100, 'x'), "image size 32768x32768 exceeds the limit"},
      {"bomb.ppm", "P6\n32768 32768\n255\n", "image size 32768x32768 exceeds the limit"},
      // Within the pixel limit but far more data than the file can hold (compressed: 2048:1).
      {"cut.png", PngHeaderOnly(6000, 6000), "truncated file: the header declares 6000x6000 pixels"},
      {"cut.jpg", PatchJpegSize(jpeg16, 8000, 8000), "truncated file: the header declares 8000x8000"},
      {"cut.tif", TiffHeader(7000, 7000, 8, "abcd"), "truncated file: the header declares 7000x7000"},
      {"cut_raw.tif", TiffHeader(700, 700, 1, "abcd"), "truncated file: the header declares 700x700"},
      {"cut.pgm", "P5\n5000 5000\n255\n" + std::string(1000, 'x'), "truncated PGM (1000 data bytes, 25000000"},
  };
  for (const Case& c : cases) {
    g_largest = 0;
    g_track = true;
    const ImageReadResult r = DecodeImage(Bytes(c.bytes), c.name);
    g_track = false;
    EXPECT_EQ(r.status, Status::kInvalidInput) << c.name;
    EXPECT_EQ(r.message.rfind(c.name + ": ", 0), 0u) << r.message;
    EXPECT_NE(r.message.find(c.expect), std::string::npos) << c.name << ": " << r.message;
    EXPECT_LT(g_largest.load(), size_t{1} << 20) << c.name;  // nothing of the image's size
  }
  // BI_BITFIELDS masks: one contiguous run each, else refused (a fuzzed 0xff00ff mask gave pixels
  // above max_value); a contiguous mask reads its run scaled to 0..255.
  for (const uint32_t red_mask : {0x00ff00ffu, 0x00ff0000u}) {
    std::string bf = BmpBytes(1, 1, 32, {200, 100, 50}, false);
    std::string masks;
    Put32(masks, red_mask), Put32(masks, 0x0000ff00u), Put32(masks, 0x000000ffu);
    bf.insert(54, masks);
    bf.replace(2, 4, std::string({static_cast<char>(bf.size()), 0, 0, 0}));
    bf.replace(10, 4, std::string("\x42\0\0\0", 4));  // pixels at 66
    bf.replace(30, 4, std::string("\x03\0\0\0", 4));  // compression 3, BI_BITFIELDS
    const ImageReadResult r = DecodeImage(Bytes(bf), "m.bmp");
    if (red_mask == 0x00ff00ffu) {
      EXPECT_EQ(r.status, Status::kInvalidInput);
      EXPECT_NE(r.message.find("bit field mask 0x00ff00ff is not one contiguous run"), std::string::npos) << r.message;
    } else {
      ASSERT_TRUE(r.IsUsable()) << r.message;
      EXPECT_NEAR(r.image.pixels[0], 0.299 * 200 + 0.587 * 100 + 0.114 * 50, 0.51);  // BT.601
    }
  }
  // BMP header declaring 30000 x 30000 (900 Mpx), 54 bytes.
  std::string bmp = BmpBytes(1, 1, 24, {1, 2, 3}, false);
  bmp.replace(18, 4, std::string("\x30\x75\0\0", 4)).replace(22, 4, std::string("\x30\x75\0\0", 4));
  EXPECT_NE(DecodeImage(Bytes(bmp), "b.bmp").message.find("30000x30000 exceeds the limit"), std::string::npos);
  // 2^31 - 1 columns x 2^31 - 1 rows (top-down), 24-bit: the data size (6.4e9 bytes a row) exceeds
  // 64 bits, which the sanitizer build reports as an overflow unless it is computed in 128 bits.
  std::string wide = BmpBytes(1, 1, 24, {1, 2, 3}, false);
  wide.replace(18, 4, std::string("\xff\xff\xff\x7f", 4)).replace(22, 4, std::string("\x01\0\0\x80", 4));
  EXPECT_NE(DecodeImage(Bytes(wide), "w.bmp").message.find("2147483647x2147483647 exceeds the limit"), std::string::npos)
      << DecodeImage(Bytes(wide), "w.bmp").message;
  // A smaller configured limit refuses a real-sized image; an invalid one is an error.
  ImageReadOptions small;
  small.max_pixels = 100;
  EXPECT_NE(DecodeImage(Bytes(jpeg16), "s.jpg", small).message.find("16x16 exceeds the limit of 100 pixels"),
            std::string::npos);
  small.max_pixels = 256;
  EXPECT_TRUE(DecodeImage(Bytes(jpeg16), "s.jpg", small).IsUsable());
  small.max_file_bytes = 10;
  EXPECT_NE(DecodeImage(Bytes(jpeg16), "s.jpg", small).message.find("exceeds the limit of 10 bytes"), std::string::npos);
  small.max_file_bytes = 0;
  EXPECT_NE(DecodeImage(Bytes(jpeg16), "s.jpg", small).message.find("max_file_bytes"), std::string::npos);
}

TEST(ImageFormats, DevicesAndOversizedFiles) {
  // /dev/zero: refused on its first 8 bytes (not an image), never read to the end.
  const ImageReadResult z = ReadImage("/dev/zero");
  EXPECT_EQ(z.message, "/dev/zero: not a JPEG, TIFF, PNG, BMP, PGM or PPM file (unknown magic bytes)");
  EXPECT_EQ(ReadImage("/dev/null").message, "/dev/null: empty file");
  EXPECT_EQ(ReadImage("/tmp").message, "/tmp: is a directory, not an image file");
  const auto path = fs::temp_directory_path() / ("eyeinhand_big_" + std::to_string(::getpid()) + ".pgm");
  std::ofstream(path, std::ios::binary) << "P5\n100 100\n255\n" << std::string(10000, 'a');
  ImageReadOptions o;
  o.max_file_bytes = 5000;
  EXPECT_EQ(ReadImage(path.string(), o).message,
            path.string() + ": file of " + std::to_string(fs::file_size(path)) + " bytes exceeds the limit of 5000 bytes");
  EXPECT_TRUE(ReadImage(path.string()).IsUsable());
  fs::remove(path);
}

TEST(ImageFormats, TruncatedAndCorruptFilesOfEveryFormat) {
  const std::vector<uint16_t> rgb = BlockRgb(48, 32, 1);
  std::vector<uint16_t> gray(48 * 32);
  for (size_t i = 0; i < gray.size(); ++i) gray[i] = static_cast<uint16_t>(i % 251);
  TiffSpec lzw;
  lzw.compression = COMPRESSION_LZW;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"a.jpg", JpegBytes(48, 32, 3, rgb, false, 90)},
      {"p.jpg", JpegBytes(48, 32, 3, rgb, true, 90)},
      {"a.png", PngBytes(48, 32, PNG_COLOR_TYPE_RGB, 8, rgb)},
      {"a.tif", TiffBytes(48, 32, TiffSpec(), gray)},
      {"l.tif", TiffBytes(48, 32, lzw, gray)},
      {"a.bmp", BmpBytes(48, 32, 24, rgb, false)},
  };
  for (const auto& [name, bytes] : files) {
    ASSERT_TRUE(DecodeImage(Bytes(bytes), name).IsUsable()) << name;
    for (double f : {0.05, 0.3, 0.6, 0.95}) {
      const size_t cut = static_cast<size_t>(f * bytes.size());
      const ImageReadResult r = DecodeImage(Bytes(bytes.substr(0, cut)), name);
      EXPECT_EQ(r.status, Status::kInvalidInput) << name << " cut at " << cut;
      EXPECT_EQ(r.message.rfind(name + ": ", 0), 0u) << r.message;
      EXPECT_EQ(r.message.find('\n'), std::string::npos) << r.message;
    }
    // Flipped bytes in the data: an error or an image, never a crash (sanitizer builds check more).
    std::string bad = bytes;
    for (size_t i = bytes.size() / 3; i < bytes.size(); i += 7) bad[i] = static_cast<char>(bad[i] ^ 0xa5);
    const ImageReadResult r = DecodeImage(Bytes(bad), name);
    if (!r.IsUsable()) EXPECT_EQ(r.message.rfind(name + ": ", 0), 0u) << r.message;
  }
}

}  // namespace
}  // namespace eyeinhand
