// Camera files of other tools, read and written (docs/formats.md, "Camera files of other tools"):
//
//   json         CAMERA.json / RESULT.json (observations_json.h)
//   opencv-yaml  cv::FileStorage YAML: %YAML:1.0, image_width, image_height, camera_matrix and
//                distortion_coefficients as !!opencv-matrix (the layout of OpenCV's calibration
//                sample, whose other keys are accepted and ignored)
//   opencv-xml   the same in cv::FileStorage XML (<opencv_storage>, type_id="opencv-matrix")
//   ros          ROS camera_info YAML (camera_calibration_parsers): distortion_model plumb_bob
//   visp         ViSP vpXmlParserCamera XML: perspectiveProjWithoutDistortion /
//                perspectiveProjWithDistortion (px, py, u0, v0, kud, kdu)
//   kalibr       Kalibr camchain YAML, one camera cam0: pinhole-radtan (or pinhole-none)
//
// Every format stores a pinhole K and (for the opencv model) OpenCV's k1, k2, p1, p2, k3, or a
// subset. A camera the format cannot hold exactly is refused with an InputError naming the format
// and the reason (never truncated): e.g. an opencv camera with k3 != 0 in kalibr (radtan has four
// coefficients), opencv k2/p1/p2/k3 != 0 in visp (one radial term), or the rr0994 model with
// kd != 0 and fx != fy (its radial term is in pixels, not normalised coordinates; with fx = fy it is
// the opencv k1 = kd fx^2 exactly). Reading gives the opencv model.
//
// ViSP's kud is OpenCV's k1 (u = u0 + px x (1 + kud r^2), r^2 = x^2 + y^2 normalised). Its kdu,
// the approximate inverse x = (u - u0)(1 + kdu rd^2)/px, is ignored on reading; on writing it is the
// least-squares fit of that inverse to the exact one over a 33 x 33 grid of the image.
//
// Readers throw InputError "FILE: ..." (line numbers where the parser gives them); unknown keys of
// a format are errors.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "eyeinhand/camera/camera.h"

namespace eyeinhand {

enum class CameraFormat { kJson, kOpenCvYaml, kOpenCvXml, kRosYaml, kVispXml, kKalibrYaml };

// "json", "opencv-yaml", "opencv-xml", "ros", "visp", "kalibr".
std::string_view CameraFormatName(CameraFormat format);
std::optional<CameraFormat> CameraFormatFromName(std::string_view name);
// "json, opencv-yaml, ..." for messages and --help.
std::string CameraFormatNames();

// The output format implied by a file name: .json -> json, .yml/.yaml -> opencv-yaml,
// .xml -> opencv-xml; nullopt for any other extension.
std::optional<CameraFormat> CameraFormatFromExtension(std::string_view path);

// The format of a camera file from its content; nullopt when it is none of them.
std::optional<CameraFormat> DetectCameraFormat(std::string_view text);

// Parses a camera from `text` in `format` (kJson: CAMERA.json or RESULT.json). `file` names the
// source in messages.
Camera CameraFromText(std::string_view text, CameraFormat format, const std::string& file);

// The file text of `camera` in `format` (kJson: CAMERA.json). Throws InputError
// "FILE: FORMAT cannot hold ...: REASON" (FILE = `file`, or "camera" when empty) when the format
// cannot hold the camera exactly.
std::string CameraToText(const Camera& camera, CameraFormat format, const std::string& file = "");

// Reads a camera file of any format above, detected from its content.
Camera ReadCameraFile(const std::string& path);

// ViSP's kdu for a camera whose distortion is k1 only (see above).
double VispKduFromK1(const Camera& camera);

}  // namespace eyeinhand
