// Peak memory of each reader against what its content needs (issue: no input may make the tool
// allocate far beyond its content). One reader per process run:
//
//   build/bench/reader_memory_benchmark KIND FILE [WARMUP_FILE]
//
// KIND: image (ReadImage), observations (ReadObservations, OBS.json), handeye_data (ReadHandEyeData,
// DATA.json). Prints one line: kind, file bytes, content bytes, peak resident growth during the read
// (getrusage), peak / content. WARMUP_FILE, a small file of the same kind, is read first so that
// the growth counts the data, not the code pages and allocator state of a reader's first use. "Content" is the decoded data the reader returns, in the library's
// representation: GrayImage samples (2 bytes each), PointObservation (80 bytes) per point plus the
// view and pose records. bench/reader_memory.sh makes valid inputs of a few sizes and runs each.
#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "eyeinhand/image/image_io.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/error.h"

namespace {

long PeakRssKiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// Reads `file` with the reader of `kind`; the size of its content in the library's representation.
double ReadContent(const std::string& kind, const std::string& file) {
  using namespace eyeinhand;
  double content = 0.0;
  if (kind == "image") {
    const ImageReadResult r = ReadImage(file);
    if (!r.IsUsable()) throw InputError(r.message);
    content = static_cast<double>(r.image.pixels.size()) * sizeof(uint16_t);
  } else if (kind == "observations") {
    const Observations o = ReadObservations(file);
    for (const View& v : o.views) content += sizeof(View) + v.name.size() + v.points.size() * sizeof(PointObservation);
  } else if (kind == "handeye_data") {
    const HandEyeData d = ReadHandEyeData(file);
    for (const HandEyePose& p : d.poses)
      content += sizeof(HandEyePose) + p.name.size() + p.points.size() * sizeof(PointObservation);
  } else {
    throw InputError("unknown kind '" + kind + "'");
  }
  return content;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace eyeinhand;
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: reader_memory_benchmark image|observations|handeye_data FILE [WARMUP_FILE]\n");
    return 2;
  }
  const std::string kind = argv[1], file = argv[2];
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(file, ec);
  if (ec) {
    std::fprintf(stderr, "%s: %s\n", file.c_str(), ec.message().c_str());
    return 2;
  }
  double content = 0.0;
  long before = 0;
  try {
    if (argc == 4) ReadContent(kind, argv[3]);
    before = PeakRssKiB();
    content = ReadContent(kind, file);
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const double peak = (PeakRssKiB() - before) * 1024.0;
  std::printf("%-13s %12.0f %12.0f %12.0f %6.2f  %s\n", kind.c_str(), static_cast<double>(file_bytes), content, peak,
              peak / content, std::filesystem::path(file).filename().c_str());
  return 0;
}
