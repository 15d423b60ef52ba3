// libFuzzer harness for the readers of other tools' text formats: the fuzzer's bytes are written to
// a file and read with the reader of one kind, fixed when the harness is compiled
// (EYEINHAND_FUZZ_KIND, one executable fuzz_text_<kind> per kind, fuzz/CMakeLists.txt, so that each
// holds only its own reader's code):
//   camera_file  ReadCameraFile (OpenCV YAML/XML, ROS camera_info, ViSP XML, Kalibr camchain, JSON;
//                the format detected from the content)
//   urdf         ReadUrdfRobot; the input's first line names the chain ("BASE_LINK TIP_LINK"), the
//                rest is the URDF
//   pose_stream  ReadPoseStream, as CSV and as TUM
//   visp_pose    ReadVispPoseYaml (vpPoseVector YAML)
// A reader may refuse the input with InputError or InvalidArgument; anything else (another
// exception, a crash, a sanitizer report, a leak, a timeout) is a finding. What a reader accepts
// must be usable: a valid camera with finite parameters, finite forward kinematics, a stream of
// strictly increasing times with finite poses and rotation matrices.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/pose_formats.h"
#include "eyeinhand/io/urdf_robot.h"
#include "eyeinhand/util/error.h"
#include "fuzz_util.h"

namespace {

using namespace eyeinhand;
using fuzz::Finite;
using fuzz::Require;
bool IsRotation(const Eigen::Matrix3d& r) {
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0.0;
}

enum class Kind { kCameraFile, kUrdf, kPoseStream, kVispPose };
#ifndef EYEINHAND_FUZZ_KIND
#error "compile with -DEYEINHAND_FUZZ_KIND=<one of Kind's enumerators> (fuzz/CMakeLists.txt)"
#endif
constexpr Kind kKind = Kind::EYEINHAND_FUZZ_KIND;

void ReadOne(const std::string& path, const uint8_t* data, size_t size) {
  if constexpr (kKind == Kind::kCameraFile) {
    fuzz::WriteInput(path, data, size);
    const Camera camera = ReadCameraFile(path);
    Require(camera.IsValid(), "valid camera");
    for (double p : camera.params()) Require(std::isfinite(p), "finite camera parameters");
  } else if constexpr (kKind == Kind::kUrdf) {
    // First line: the chain's base and tip links; the rest: the URDF.
    const std::string text(reinterpret_cast<const char*>(data), size);
    const std::size_t nl = text.find('\n');
    if (nl == std::string::npos) return;
    const std::string names = text.substr(0, nl);
    const std::size_t space = names.find(' ');
    if (space == std::string::npos) return;
    UrdfChainOptions options;
    options.base_link = names.substr(0, space);
    options.tip_link = names.substr(space + 1);
    if (!options.IsValid()) return;
    fuzz::WriteInput(path, data + nl + 1, size - nl - 1);
    const RobotModel robot = ReadUrdfRobot(path, options);
    Require(Finite(robot.BaseFromWrist(robot.Zeros())), "finite forward kinematics");
  } else if constexpr (kKind == Kind::kPoseStream) {
    fuzz::WriteInput(path, data, size);
    for (PoseStreamFormat format : {PoseStreamFormat::kCsv, PoseStreamFormat::kTum}) {
      try {
        const PoseStream stream = ReadPoseStream(path, format);
        Require(IsTimeSorted(stream.poses), "strictly increasing times");
        for (const StampedPose& p : stream.poses)
          Require(std::isfinite(p.time) && Finite(p.pose) && IsRotation(p.pose.rotation), "finite poses");
      } catch (const InputError&) {
      } catch (const InvalidArgument&) {
      }
    }
  } else if constexpr (kKind == Kind::kVispPose) {
    fuzz::WriteInput(path, data, size);
    const Rigid3 pose = ReadVispPoseYaml(path);
    Require(Finite(pose) && IsRotation(pose.rotation), "finite pose");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    static const std::string path = fuzz::InputPath("eyeinhand_fuzz_text_", "");
    ReadOne(path, data, size);
  } catch (const InputError&) {
  } catch (const InvalidArgument&) {
  }
  return 0;
}
