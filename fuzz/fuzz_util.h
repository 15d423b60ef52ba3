// Helpers shared by the libFuzzer harnesses of fuzz/: a violated invariant is a finding (abort, so
// that libFuzzer keeps the input), and the fuzzer's bytes go through a file of this process so that
// the readers under test see them as users' files.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "eyeinhand/geometry/rigid3.h"

namespace eyeinhand::fuzz {

inline void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
    std::abort();
  }
}

inline bool Finite(const Rigid3& t) { return t.rotation.allFinite() && t.translation.allFinite(); }

// $EYEINHAND_FUZZ_TMP (default /tmp) / <prefix><pid><extension>: one file per harness process.
inline std::string InputPath(const char* prefix, const char* extension) {
  const char* dir = std::getenv("EYEINHAND_FUZZ_TMP");
  return std::string(dir ? dir : "/tmp") + "/" + prefix + std::to_string(getpid()) + extension;
}

// Writes the bytes to `path` (an I/O failure is not the reader's: abort).
inline void WriteInput(const std::string& path, const uint8_t* data, std::size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
}

}  // namespace eyeinhand::fuzz
