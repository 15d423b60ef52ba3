// Camera files of other tools, read and written (docs/formats.md, "Camera files of other tools"):
//
//   json         CAMERA.json / RESULT.json (observations_json.h)
//   opencv-yaml  cv::FileStorage YAML: %YAML:1.0, image_width, image_height, camera_matrix and
//                distortion_coefficients as !!opencv-matrix (the layout of OpenCV's calibration
//                sample, whose other keys are accepted and ignored); 4/5/8/12/14 coefficients, or
//                4 with fisheye_model: 1 (cv::fisheye)
//   opencv-xml   the same in cv::FileStorage XML (<opencv_storage>, type_id="opencv-matrix")
//   ros          ROS camera_info YAML (camera_calibration_parsers): distortion_model plumb_bob,
//                rational_polynomial or equidistant
//   visp         ViSP vpXmlParserCamera XML: perspectiveProjWithoutDistortion /
//                perspectiveProjWithDistortion (px, py, u0, v0, kud, kdu)
//   kalibr       Kalibr camchain YAML, one camera cam0: pinhole-radtan, pinhole-equidistant,
//                pinhole-none, ds-none, eucm-none
//
// What each format holds, by camera model (anything else is refused):
//   opencv           all but visp (visp: k1 only; kalibr: k3 = 0); rr0994 with kd = 0, or fx = fy
//                    (then it is the opencv k1 = kd fx^2 exactly; its radial term is in pixels)
//   opencv-rational  opencv-yaml/xml (8 or 12 coefficients), ros (8: no thin prism)
//   fisheye          opencv-yaml/xml (fisheye_model 1), ros (equidistant), kalibr (equidistant)
//   double-sphere    kalibr (ds: intrinsics xi alpha fu fv pu pv)
//   eucm             kalibr (eucm: intrinsics alpha beta fu fv pu pv)
// The skew of the pinhole models must be 0 (none of the formats writes it). A camera the format
// cannot hold exactly is refused with an InputError naming the format and the reason (never
// truncated). Reading gives the model the file names; a rational file whose k4..k6 and s1..s4 are
// all zero gives the opencv model.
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
