// libFuzzer harness for the JSON readers: the fuzzer's bytes are written to a file and read with
// the reader of one file kind, fixed when the harness is compiled (EYEINHAND_FUZZ_KIND, one
// executable fuzz_json_<kind> per kind, fuzz/CMakeLists.txt): each executable holds only the code
// of its own reader, so that scripts/fuzz_closure.py can tell which commits change what it runs. A reader may refuse the input with InputError (bad input) or
// InvalidArgument (a model the library refuses); anything else (another exception, a crash, a
// sanitizer report, a leak, a timeout) is a finding. What a reader accepts must be finite. The file
// readers of OBS.json and DATA.json stream the file; the same text parsed whole and read by the
// document codec must be accepted or refused alike, and give the same content.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/image_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/util/error.h"
#include "fuzz_util.h"

namespace {

using namespace eyeinhand;
using fuzz::Finite;
using fuzz::Require;

enum class Kind { kObservations, kCamera, kTarget, kPose, kRobot, kIdentify, kHandEyeData, kHandEyeResult, kMoveit };
#ifndef EYEINHAND_FUZZ_KIND
#error "compile with -DEYEINHAND_FUZZ_KIND=<one of Kind's enumerators> (fuzz/CMakeLists.txt)"
#endif
constexpr Kind kKind = Kind::EYEINHAND_FUZZ_KIND;

// The result of f(), or nullopt when it refuses the input.
template <typename F>
auto Accepted(F&& f) -> std::optional<decltype(f())> {
  try {
    return f();
  } catch (const InputError&) {
  } catch (const InvalidArgument&) {
  }
  return std::nullopt;
}

void ReadOne(const std::string& path, std::string_view text) {
  if constexpr (kKind == Kind::kObservations) {
    const auto streamed = Accepted([&] { return ReadObservations(path); });
    const auto document =
        Accepted([&] { return ObservationsFromJson(JsonField(ParseJsonText(text, path), path)); });
    Require(streamed.has_value() == document.has_value(), "streamed and document readers agree");
    if (!streamed) return;
    for (const View& v : streamed->views)
      for (const PointObservation& p : v.points) Require(p.object.allFinite() && p.image.allFinite(), "finite points");
    Require(ObservationsToJson(*streamed) == ObservationsToJson(*document), "streamed and document readers agree");
  } else if constexpr (kKind == Kind::kCamera) {
    Require(ReadCamera(path).IsValid(), "valid camera");
  } else if constexpr (kKind == Kind::kTarget) {
    const DiskGridTarget t = ReadTarget(path);
    Require(t.rows >= 1 && t.cols >= 1 && t.pitch > 0 && t.radius > 0, "valid target");
  } else if constexpr (kKind == Kind::kPose) {
    const JsonDocument doc = ReadJsonFile(path);
    Require(Finite(PoseFromJson(JsonField(doc.json, doc.file))), "finite pose");
  } else if constexpr (kKind == Kind::kRobot) {
    const RobotModel robot = ReadRobot(path);
    Require(Finite(robot.BaseFromWrist(robot.Zeros())), "finite forward kinematics");
  } else if constexpr (kKind == Kind::kIdentify) {
    const IdentifyData d = ReadIdentifyData(path);
    Require(d.pixel_sigma > 0 && d.pose_sigma > 0, "positive sigmas");
  } else if constexpr (kKind == Kind::kHandEyeData) {
    // The file reader also estimates the poses given by points only (which the codec does not).
    const auto streamed = Accepted([&] { return ReadHandEyeData(path); });
    const auto document =
        Accepted([&] { return HandEyeDataFromJson(JsonField(ParseJsonText(text, path), path)); });
    Require(document.has_value() || !streamed.has_value(), "streamed and document readers agree");
    if (!streamed) return;
    Require(streamed->poses.size() == document->poses.size(), "streamed and document readers agree");
    for (std::size_t i = 0; i < streamed->poses.size(); ++i) {
      const HandEyePose& p = streamed->poses[i];
      Require(Finite(p.base_from_wrist) && Finite(p.cam_from_object.value()), "finite poses");
      Require(p.name == document->poses[i].name && p.points.size() == document->poses[i].points.size() &&
                  p.base_from_wrist.translation == document->poses[i].base_from_wrist.translation,
              "streamed and document readers agree");
    }
  } else if constexpr (kKind == Kind::kHandEyeResult) {
    Require(Finite(ReadHandEyeFile(path).wrist_from_cam), "finite wrist_from_cam");
  } else if constexpr (kKind == Kind::kMoveit) {
    for (const auto& [a, b] : ReadMoveitPoseSamples(path)) Require(Finite(a) && Finite(b), "finite samples");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = fuzz::InputPath("eyeinhand_fuzz_", ".json");
  fuzz::WriteInput(path, data, size);
  try {
    ReadOne(path, std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const InputError&) {
  } catch (const InvalidArgument&) {
  }
  return 0;
}
