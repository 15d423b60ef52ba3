// libFuzzer harness for the image reader: the bytes go through DecodeImage, the generic decoder that
// picks the format by its magic bytes (so every format it supports is covered). It must return a
// status, never throw or crash; an accepted image has the size it claims and pixels within max_value.
#include <cstddef>
#include <cstdint>

#include "eyeinhand/image/image_io.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const eyeinhand::ImageReadResult r = eyeinhand::DecodeImage({data, size}, "fuzz");
  if (!r.IsUsable()) return 0;
  const eyeinhand::GrayImage& im = r.image;
  eyeinhand::fuzz::Require(im.width > 0 && im.height > 0 &&
                               im.pixels.size() == static_cast<size_t>(im.width) * static_cast<size_t>(im.height) &&
                               im.max_value >= 1 && im.max_value <= 65535,
                           "decoded image inconsistent");
  for (uint16_t v : im.pixels) eyeinhand::fuzz::Require(v <= im.max_value, "pixel above max_value");
  return 0;
}
