#include "eyeinhand/image/image_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace eyeinhand {
namespace {

std::span<const uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

GrayImage Ramp(int w, int h, int max_value) {
  GrayImage img(w, h, max_value);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img(x, y) = static_cast<uint16_t>((x * 37 + y * 101) % (max_value + 1));
  return img;
}

TEST(ImageIo, PngRoundTrip8And16Bit) {
  for (int max_value : {255, 65535}) {
    const GrayImage img = Ramp(37, 23, max_value);
    const ImageEncodeResult enc = EncodeImage(img, ImageFormat::kPng);
    ASSERT_TRUE(enc.IsUsable()) << enc.message;
    const ImageReadResult dec = DecodeImage(Bytes(enc.bytes), "mem.png");
    ASSERT_TRUE(dec.IsUsable()) << dec.message;
    EXPECT_EQ(dec.image.width, 37);
    EXPECT_EQ(dec.image.height, 23);
    EXPECT_EQ(dec.image.max_value, max_value);
    EXPECT_EQ(dec.image.pixels, img.pixels);
  }
}

TEST(ImageIo, PgmRoundTripBinaryAndAscii) {
  for (int max_value : {255, 1023, 65535}) {
    const GrayImage img = Ramp(19, 11, max_value);
    const ImageEncodeResult enc = EncodeImage(img, ImageFormat::kPgm);
    ASSERT_TRUE(enc.IsUsable());
    const ImageReadResult dec = DecodeImage(Bytes(enc.bytes));
    ASSERT_TRUE(dec.IsUsable()) << dec.message;
    EXPECT_EQ(dec.image.max_value, max_value);
    EXPECT_EQ(dec.image.pixels, img.pixels);
  }
  const std::string ascii = "P2\n# a comment\n3 2\n# another\n15\n0 1 2\n13 14 15\n";
  const ImageReadResult dec = DecodeImage(Bytes(ascii));
  ASSERT_TRUE(dec.IsUsable()) << dec.message;
  EXPECT_EQ(dec.image.max_value, 15);
  EXPECT_EQ(dec.image.pixels, (std::vector<uint16_t>{0, 1, 2, 13, 14, 15}));
}

TEST(ImageIo, BadFilesGiveClearErrors) {
  const GrayImage img = Ramp(64, 64, 255);
  const std::string png = EncodeImage(img, ImageFormat::kPng).bytes;
  // Truncated PNG: every cut must fail cleanly, never crash.
  for (size_t cut : {size_t{8}, size_t{20}, size_t{40}, png.size() / 2, png.size() - 13}) {
    const ImageReadResult r = DecodeImage(Bytes(png.substr(0, cut)), "cut.png");
    EXPECT_EQ(r.status, Status::kInvalidInput) << cut;
    EXPECT_NE(r.message.find("cut.png: cannot decode PNG"), std::string::npos) << r.message;
  }
  // Corrupt data after a valid header.
  std::string corrupt = png;
  for (size_t i = 60; i < corrupt.size() - 20; ++i) corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5a);
  EXPECT_EQ(DecodeImage(Bytes(corrupt), "x.png").status, Status::kInvalidInput);
  // Wrong magic, empty, unsupported Netpbm type, bad maxval, truncated PGM.
  auto msg = [](const std::string& bytes) { return DecodeImage(Bytes(bytes), "f").message; };
  EXPECT_NE(msg("GIF89a....").find("unknown magic"), std::string::npos);
  EXPECT_NE(msg("P4\n2 2\n..").find("unsupported Netpbm type P4"), std::string::npos);
  EXPECT_NE(msg("").find("empty"), std::string::npos);
  EXPECT_NE(msg("P5\n2 2\n70000\n........").find("unsupported PGM maxval 70000"), std::string::npos);
  EXPECT_NE(msg("P5\n2 2\n0\n....").find("maxval 0"), std::string::npos);
  EXPECT_NE(msg("P5\n4 4\n255\nabc").find("truncated PGM"), std::string::npos);
  EXPECT_NE(msg("P5\n4 x\n255\n").find("malformed PGM header"), std::string::npos);
  EXPECT_NE(msg("P2\n2 2\n255\n1 2 3 x").find("truncated or malformed ASCII PGM"), std::string::npos);
  EXPECT_NE(msg("P2\n2 1\n10\n1 11").find("exceeds maxval"), std::string::npos);
  // Missing file.
  const ImageReadResult missing = ReadImage("/nonexistent/dir/none.png");
  EXPECT_EQ(missing.status, Status::kInvalidInput);
  EXPECT_EQ(missing.message, "/nonexistent/dir/none.png: cannot open file");
}

TEST(ImageIo, WriteAndReadFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "eyeinhand_image_io_test";
  std::filesystem::create_directories(dir);
  const GrayImage img = Ramp(10, 7, 255);
  for (const char* name : {"a.png", "a.PGM"}) {
    const std::string path = (dir / name).string();
    ASSERT_TRUE(WriteImage(path, img).IsUsable());
    const ImageReadResult r = ReadImage(path);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_EQ(r.image.pixels, img.pixels);
  }
  EXPECT_FALSE(WriteImage((dir / "a.jpg").string(), img).IsUsable());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand
