#include "eyeinhand/io/camera_formats.h"

#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

// ---------------------------------------------------------------------------------------------
// The content every format stores: a pinhole K and the coefficients of one model, in the model's
// parameter order after fx, fy, cx, cy (camera_models.h): opencv k1 k2 p1 p2 k3; opencv-rational
// k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 (OpenCV's distCoeffs order); fisheye k1 k2 k3 k4;
// double-sphere xi alpha; eucm alpha beta. The skew is never stored (0).

struct Pinhole {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  CameraModelId model = CameraModelId::kOpenCv;
  std::array<double, 12> d{};
};

bool AllZero(const Pinhole& p, int from, int to) {
  return std::all_of(p.d.begin() + from, p.d.begin() + to, [](double x) { return x == 0.0; });
}

[[noreturn]] void CannotHold(const std::string& file, CameraFormat format, const std::string& why) {
  throw InputError((file.empty() ? std::string("camera") : file) + ": " +
                   std::string(CameraFormatName(format)) + " cannot hold this camera: " + why);
}

std::string G17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The camera as K + OpenCV distortion, exactly, or an error.
Pinhole PinholeOf(const Camera& camera, CameraFormat format, const std::string& file) {
  Pinhole p;
  p.width = camera.width();
  p.height = camera.height();
  p.fx = camera.fx();
  p.fy = camera.fy();
  p.cx = camera.cx();
  p.cy = camera.cy();
  switch (camera.model()) {
    case CameraModelId::kRr0994: {
      const double kd = camera.Param("kd");
      if (kd != 0.0) {
        if (camera.fx() != camera.fy()) {
          CannotHold(file, format,
                     "model rr0994 with kd = " + G17(kd) + " and fx != fy (" + G17(camera.fx()) +
                         " vs " + G17(camera.fy()) +
                         "): its radial term is in pixels and has no equivalent in normalised "
                         "coordinates; calibrate with --model opencv (or --equal-focal)");
        }
        p.d[0] = kd * camera.fx() * camera.fx();  // (fx x)^2 + (fx y)^2 = fx^2 r^2
      }
      return p;
    }
    case CameraModelId::kOpenCv:
    case CameraModelId::kRational:
      if (camera.Param("skew") != 0.0)
        CannotHold(file, format, "skew = " + G17(camera.Param("skew")) + " (not written here)");
      break;
    default: break;
  }
  p.model = camera.model();
  // Every parameter after fx fy cx cy but the skew (the last of the pinhole models).
  const bool skewed = camera.ParamIndex("skew") >= 0;
  for (int i = 4; i < camera.NumParams() - (skewed ? 1 : 0); ++i) p.d[i - 4] = camera.params()[i];
  return p;
}

[[noreturn]] void NoModel(const Pinhole& p, CameraFormat format, const std::string& file) {
  CannotHold(file, format, "model " + std::string(CameraModelName(p.model)) + " has no "
                           "equivalent in this format");
}

// Requires the named distortion coefficients (indices into k1 k2 p1 p2 k3) to be zero.
void RequireZero(const Pinhole& p, std::initializer_list<int> indices, CameraFormat format,
                 const std::string& file, const std::string& what) {
  static constexpr std::array<const char*, 5> kNames = {"k1", "k2", "p1", "p2", "k3"};
  for (int i : indices) {
    if (p.d[i] != 0.0) {
      CannotHold(file, format, std::string(kNames[i]) + " = " + G17(p.d[i]) + " (" + what + ")");
    }
  }
}

// The camera of a file; a rational file whose k4..k6, s1..s4 are all zero gives the opencv model.
Camera CameraOf(const Pinhole& p, const std::string& file) {
  CameraModelId model = p.model;
  if (model == CameraModelId::kRational && AllZero(p, 5, 12)) model = CameraModelId::kOpenCv;
  std::vector<double> params = {p.fx, p.fy, p.cx, p.cy};
  const int n = NumCameraParams(model);
  const bool skewed = model == CameraModelId::kOpenCv || model == CameraModelId::kRational;
  for (int i = 4; i < n - (skewed ? 1 : 0); ++i) params.push_back(p.d[i - 4]);
  if (skewed) params.push_back(0.0);
  if (p.width < 1 || p.height < 1) throw InputError(file + ": invalid camera: image size must be positive");
  Camera cam(model, p.width, p.height, params);
  std::string why;
  if (!cam.IsValid(&why)) throw InputError(file + ": invalid camera: " + why);
  return cam;
}

// Strict number parsing: the whole token, finite.
std::optional<double> ParseNumber(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double x = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(x)) {
    return std::nullopt;
  }
  return x;
}

// Checks the 3x3 K (row-major) and stores it.
void SetK(const std::vector<double>& k, Pinhole* p, const std::function<void(std::string)>& fail) {
  if (k[1] != 0.0) fail("skew K[0][1] = " + G17(k[1]) + " is not supported (must be 0)");
  if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    fail("not a camera matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  p->fx = k[0];
  p->cx = k[2];
  p->fy = k[4];
  p->cy = k[5];
}

// OpenCV's distortion vector: 4, 5, 8, 12 or 14 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4
// [tx ty]]]]): the opencv-rational model (opencv when k4.. are zero); the tilt terms must be zero.
void SetOpenCvDistortion(const std::vector<double>& d, Pinhole* p,
                         const std::function<void(std::string)>& fail) {
  const std::size_t n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    fail("expected 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(n));
  }
  p->model = CameraModelId::kRational;
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 12); ++i) p->d[i] = d[i];
  for (std::size_t i = 12; i < n; ++i) {
    if (d[i] != 0.0) {
      fail("coefficient " + std::to_string(i) + " = " + G17(d[i]) +
           " (tilted sensor) is not supported by any camera model here");
    }
  }
}

// cv::fisheye's four coefficients k1 k2 k3 k4 (ROS "equidistant", Kalibr "equidistant").
void SetFisheyeDistortion(const std::vector<double>& d, Pinhole* p,
                          const std::function<void(std::string)>& fail) {
  if (d.size() != 4) fail("the fisheye (equidistant) model has 4 coefficients k1..k4, got " +
                          std::to_string(d.size()));
  p->model = CameraModelId::kFisheye;
  std::copy(d.begin(), d.end(), p->d.begin());
}

// ---------------------------------------------------------------------------------------------
// YAML (yaml-cpp) with field paths and line numbers in messages.

class YamlField {
 public:
  YamlField(YAML::Node node, std::string file, std::string path = "")
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& condition) const {
    std::string where = file_;
    const YAML::Mark mark = node_.Mark();
    if (mark.line >= 0) where += ":" + std::to_string(mark.line + 1);
    throw InputError(where + ": " +
                     (path_.empty() ? std::string("top level") : "field '" + path_ + "'") + ": " +
                     condition);
  }
  const YAML::Node& node() const { return node_; }

  // The member keys; fails on a non-map, a duplicate key, or a key not in `allowed`.
  std::vector<std::string> Keys(const std::set<std::string>& allowed) const {
    if (!node_.IsMap()) Fail("expected a map");
    std::vector<std::string> keys;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) Fail("expected scalar keys");
      const std::string key = kv.first.Scalar();
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
        YamlField(kv.first, file_, Child(key)).Fail("duplicate key");
      }
      if (!allowed.count(key)) {
        YamlField(kv.first, file_, Child(key)).Fail("unknown key");
      }
      keys.push_back(key);
    }
    return keys;
  }
  bool Has(const std::string& key) const { return node_.IsMap() && node_[key]; }
  YamlField operator[](const std::string& key) const {
    if (!node_.IsMap()) Fail("expected a map");
    const YAML::Node child = node_[key];
    if (!child) Fail("missing '" + key + "'");
    return YamlField(child, file_, Child(key));
  }
  std::string String() const {
    if (!node_.IsScalar()) Fail("expected a string");
    return node_.Scalar();
  }
  double Number() const {
    if (!node_.IsScalar()) Fail("expected a finite number");
    const auto x = ParseNumber(node_.Scalar());
    if (!x) Fail("'" + node_.Scalar() + "' is not a finite number");
    return *x;
  }
  int Int() const {
    const double x = Number();
    if (x != std::floor(x) || std::abs(x) > 1e9) Fail("expected an integer");
    return static_cast<int>(x);
  }
  std::vector<double> Numbers() const {
    if (!node_.IsSequence()) Fail("expected a list of numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < node_.size(); ++i) {
      v.push_back(YamlField(node_[i], file_, path_ + "[" + std::to_string(i) + "]").Number());
    }
    return v;
  }
  // {rows, cols, data} (ROS) or {rows, cols, dt, data} (OpenCV); data row-major.
  std::vector<double> Matrix(bool opencv, int* rows, int* cols) const {
    if (opencv) {
      Keys({"rows", "cols", "dt", "data"});
      const std::string dt = (*this)["dt"].String();
      if (dt != "d" && dt != "f") (*this)["dt"].Fail("expected 'd' or 'f', got '" + dt + "'");
    } else {
      Keys({"rows", "cols", "data"});
    }
    *rows = (*this)["rows"].Int();
    *cols = (*this)["cols"].Int();
    if (*rows < 0 || *cols < 0 || *rows > 1000 || *cols > 1000) Fail("bad matrix size");
    std::vector<double> data = (*this)["data"].Numbers();
    if (static_cast<long>(data.size()) != static_cast<long>(*rows) * *cols) {
      (*this)["data"].Fail("expected rows x cols = " + std::to_string(*rows * *cols) +
                           " numbers, got " + std::to_string(data.size()));
    }
    return data;
  }
  std::vector<double> MatrixOfSize(bool opencv, int rows, int cols) const {
    int r = 0, c = 0;
    std::vector<double> data = Matrix(opencv, &r, &c);
    if (r != rows || c != cols) {
      Fail("expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
           std::to_string(r) + "x" + std::to_string(c));
    }
    return data;
  }
  std::vector<double> Vector(bool opencv) const {
    int r = 0, c = 0;
    std::vector<double> data = Matrix(opencv, &r, &c);
    if (r != 1 && c != 1 && !data.empty()) Fail("expected a row or column vector");
    return data;
  }
  std::string Child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

// cv::FileStorage starts with "%YAML:1.0" (or %YAML 1.0): not a directive yaml-cpp accepts, so
// the line is blanked (line numbers stay right).
YAML::Node LoadYaml(std::string_view text, const std::string& file) {
  std::string s(text);
  if (s.rfind("%YAML:", 0) == 0 || s.rfind("%YAML ", 0) == 0) {
    s.replace(0, s.find('\n') == std::string::npos ? s.size() : s.find('\n'), "");
  }
  try {
    return YAML::Load(s);
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": malformed YAML at line " + std::to_string(e.mark.line + 1) +
                     ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

// The keys OpenCV's calibration samples (samples/cpp/calibration.cpp and the camera_calibration
// tutorial) write beside the camera: accepted and ignored.
const std::set<std::string> kOpenCvKeys = {
    "calibration_time", "nframes", "nr_of_frames", "image_width", "image_height", "board_width",
    "board_height", "square_size", "aspectRatio", "fix_aspect_ratio", "flags", "fisheye_model",
    "camera_matrix", "distortion_coefficients", "avg_reprojection_error",
    "per_view_reprojection_errors", "extrinsic_parameters", "image_points", "grid_points"};

Camera OpenCvYamlCamera(std::string_view text, const std::string& file) {
  const YamlField root(LoadYaml(text, file), file);
  root.Keys(kOpenCvKeys);
  Pinhole p;
  p.width = root["image_width"].Int();
  p.height = root["image_height"].Int();
  bool fisheye = false;
  if (root.Has("fisheye_model")) {
    const int flag = root["fisheye_model"].Int();
    if (flag != 0 && flag != 1) root["fisheye_model"].Fail("expected 0 or 1");
    fisheye = flag == 1;
  }
  const YamlField k = root["camera_matrix"];
  SetK(k.MatrixOfSize(true, 3, 3), &p, [&](const std::string& why) { k.Fail(why); });
  const YamlField d = root["distortion_coefficients"];
  (fisheye ? SetFisheyeDistortion : SetOpenCvDistortion)(
      d.Vector(true), &p, [&](const std::string& why) { d.Fail(why); });
  return CameraOf(p, file);
}

Camera RosYamlCamera(std::string_view text, const std::string& file) {
  const YamlField root(LoadYaml(text, file), file);
  root.Keys({"image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
             "distortion_coefficients", "rectification_matrix", "projection_matrix"});
  Pinhole p;
  p.width = root["image_width"].Int();
  p.height = root["image_height"].Int();
  if (root.Has("camera_name")) root["camera_name"].String();
  const YamlField k = root["camera_matrix"];
  SetK(k.MatrixOfSize(false, 3, 3), &p, [&](const std::string& why) { k.Fail(why); });
  if (root.Has("rectification_matrix")) root["rectification_matrix"].MatrixOfSize(false, 3, 3);
  if (root.Has("projection_matrix")) root["projection_matrix"].MatrixOfSize(false, 3, 4);
  const YamlField model = root["distortion_model"];
  const std::string name = model.String();
  const YamlField d = root["distortion_coefficients"];
  const std::vector<double> coeffs = d.Vector(false);
  const auto fail = [&](const std::string& why) { d.Fail(why); };
  if (name == "plumb_bob") {
    if (coeffs.size() != 5) fail("plumb_bob has 5 coefficients, got " + std::to_string(coeffs.size()));
    SetOpenCvDistortion(coeffs, &p, fail);
  } else if (name == "rational_polynomial") {
    if (coeffs.size() != 8) {
      fail("rational_polynomial has 8 coefficients, got " + std::to_string(coeffs.size()));
    }
    SetOpenCvDistortion(coeffs, &p, fail);
  } else if (name == "equidistant") {
    SetFisheyeDistortion(coeffs, &p, fail);
  } else {
    model.Fail("distortion model '" + name + "' is not supported (plumb_bob, rational_polynomial, "
               "equidistant)");
  }
  return CameraOf(p, file);
}

Camera KalibrYamlCamera(std::string_view text, const std::string& file) {
  const YamlField root(LoadYaml(text, file), file);
  if (!root.node().IsMap()) root.Fail("expected a map");
  std::set<std::string> cams;
  for (const auto& kv : root.node()) cams.insert(kv.first.Scalar());
  std::set<std::string> allowed;
  for (int i = 0; i < 16; ++i) allowed.insert("cam" + std::to_string(i));
  root.Keys(allowed);
  if (cams.size() != 1 || !cams.count("cam0")) {
    root.Fail("expected one camera, cam0 (this file holds " + std::to_string(cams.size()) +
              "); split a multi-camera chain into one file per camera");
  }
  const YamlField cam = root["cam0"];
  cam.Keys({"camera_model", "intrinsics", "distortion_model", "distortion_coeffs", "resolution",
            "rostopic", "T_cam_imu", "T_cn_cnm1", "cam_overlaps", "timeshift_cam_imu"});
  const YamlField model = cam["camera_model"];
  const std::string projection = model.String();
  if (projection != "pinhole" && projection != "ds" && projection != "eucm") {
    model.Fail("camera model '" + projection + "' is not supported (pinhole, ds, eucm)");
  }
  Pinhole p;
  const YamlField res = cam["resolution"];
  const std::vector<double> wh = res.Numbers();
  if (wh.size() != 2 || wh[0] != std::floor(wh[0]) || wh[1] != std::floor(wh[1]) || wh[0] < 1 ||
      wh[1] < 1 || wh[0] > 1e6 || wh[1] > 1e6) {
    res.Fail("expected [width, height], two positive integers");
  }
  p.width = static_cast<int>(wh[0]);
  p.height = static_cast<int>(wh[1]);
  // Kalibr's intrinsics: [fu fv pu pv], ds [xi alpha fu fv pu pv], eucm [alpha beta fu fv pu pv].
  const YamlField in = cam["intrinsics"];
  const std::vector<double> k = in.Numbers();
  const std::size_t extra = projection == "pinhole" ? 0 : 2;
  if (k.size() != 4 + extra) {
    in.Fail(projection == "pinhole" ? "expected [fu, fv, pu, pv]"
            : projection == "ds"    ? "expected [xi, alpha, fu, fv, pu, pv]"
                                    : "expected [alpha, beta, fu, fv, pu, pv]");
  }
  p.fx = k[extra];
  p.fy = k[extra + 1];
  p.cx = k[extra + 2];
  p.cy = k[extra + 3];
  const YamlField dm = cam["distortion_model"];
  const YamlField dc = cam["distortion_coeffs"];
  const std::vector<double> d = dc.Numbers();
  const std::string dist = dm.String();
  if (projection != "pinhole") {
    if (dist != "none") dm.Fail("camera model " + projection + " takes distortion model none");
    if (!d.empty()) dc.Fail("distortion model none has no coefficients");
    p.model = projection == "ds" ? CameraModelId::kDoubleSphere : CameraModelId::kEucm;
    p.d[0] = k[0];
    p.d[1] = k[1];
  } else if (dist == "radtan") {
    if (d.size() != 4) dc.Fail("radtan has 4 coefficients (k1, k2, r1, r2), got " + std::to_string(d.size()));
    std::copy(d.begin(), d.end(), p.d.begin());
  } else if (dist == "equidistant") {
    SetFisheyeDistortion(d, &p, [&](const std::string& why) { dc.Fail(why); });
  } else if (dist == "none") {
    if (!d.empty()) dc.Fail("distortion model none has no coefficients");
  } else {
    dm.Fail("distortion model '" + dist + "' is not supported (radtan, equidistant, none)");
  }
  for (const char* key : {"T_cam_imu", "T_cn_cnm1"}) {
    if (!cam.Has(key)) continue;
    const YamlField t = cam[key];
    if (!t.node().IsSequence() || t.node().size() != 4) t.Fail("expected a 4x4 matrix");
    for (std::size_t r = 0; r < 4; ++r) {
      if (YamlField(t.node()[r], file, t.Child(std::to_string(r))).Numbers().size() != 4) {
        t.Fail("expected a 4x4 matrix");
      }
    }
  }
  return CameraOf(p, file);
}

// ---------------------------------------------------------------------------------------------
// XML (tinyxml2).

[[noreturn]] void XmlFail(const std::string& file, const tinyxml2::XMLElement* e,
                          const std::string& condition) {
  throw InputError(file + ":" + std::to_string(e->GetLineNum()) + ": element <" + e->Name() +
                   ">: " + condition);
}

void ParseXml(tinyxml2::XMLDocument* doc, std::string_view text, const std::string& file) {
  if (doc->Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(file + ": malformed XML at line " + std::to_string(doc->ErrorLineNum()) + ": " +
                     doc->ErrorStr());
  }
  if (!doc->RootElement()) throw InputError(file + ": malformed XML: no root element");
}

std::string XmlText(const std::string& file, const tinyxml2::XMLElement* e) {
  if (e->FirstChildElement()) XmlFail(file, e, "expected text, found child elements");
  return e->GetText() ? e->GetText() : "";
}

double XmlNumber(const std::string& file, const tinyxml2::XMLElement* e) {
  const std::string s = XmlText(file, e);
  const auto x = ParseNumber(s);
  if (!x) XmlFail(file, e, "'" + s + "' is not a finite number");
  return *x;
}

int XmlInt(const std::string& file, const tinyxml2::XMLElement* e) {
  const double x = XmlNumber(file, e);
  if (x != std::floor(x) || std::abs(x) > 1e9) XmlFail(file, e, "expected an integer");
  return static_cast<int>(x);
}

// Child elements by name; fails on unknown or repeated names (except those in `repeatable`).
std::map<std::string, std::vector<const tinyxml2::XMLElement*>> XmlChildren(
    const std::string& file, const tinyxml2::XMLElement* parent, const std::set<std::string>& allowed,
    const std::set<std::string>& repeatable = {}) {
  std::map<std::string, std::vector<const tinyxml2::XMLElement*>> children;
  for (const auto* e = parent->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string name = e->Name();
    if (!allowed.count(name)) XmlFail(file, e, "unknown element in <" + std::string(parent->Name()) + ">");
    auto& list = children[name];
    if (!list.empty() && !repeatable.count(name)) XmlFail(file, e, "repeated element");
    list.push_back(e);
  }
  return children;
}

const tinyxml2::XMLElement* XmlRequire(
    const std::string& file, const tinyxml2::XMLElement* parent,
    const std::map<std::string, std::vector<const tinyxml2::XMLElement*>>& children,
    const std::string& name) {
  const auto it = children.find(name);
  if (it == children.end()) XmlFail(file, parent, "missing <" + name + ">");
  return it->second.front();
}

// <name type_id="opencv-matrix"><rows/><cols/><dt/><data/></name>
std::vector<double> XmlOpenCvMatrix(const std::string& file, const tinyxml2::XMLElement* e,
                                    int* rows, int* cols) {
  const char* type = e->Attribute("type_id");
  if (!type || std::string(type) != "opencv-matrix") XmlFail(file, e, "expected type_id=\"opencv-matrix\"");
  const auto c = XmlChildren(file, e, {"rows", "cols", "dt", "data"});
  *rows = XmlInt(file, XmlRequire(file, e, c, "rows"));
  *cols = XmlInt(file, XmlRequire(file, e, c, "cols"));
  if (*rows < 0 || *cols < 0 || *rows > 1000 || *cols > 1000) XmlFail(file, e, "bad matrix size");
  const auto* dt = XmlRequire(file, e, c, "dt");
  const std::string dts = XmlText(file, dt);
  if (dts != "d" && dts != "f") XmlFail(file, dt, "expected 'd' or 'f', got '" + dts + "'");
  const auto* data = XmlRequire(file, e, c, "data");
  std::istringstream in(XmlText(file, data));
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    const auto x = ParseNumber(token);
    if (!x) XmlFail(file, data, "'" + token + "' is not a finite number");
    v.push_back(*x);
  }
  if (static_cast<long>(v.size()) != static_cast<long>(*rows) * *cols) {
    XmlFail(file, data, "expected rows x cols = " + std::to_string(*rows * *cols) + " numbers, got " +
                            std::to_string(v.size()));
  }
  return v;
}

Camera OpenCvXmlCamera(std::string_view text, const std::string& file) {
  tinyxml2::XMLDocument doc;
  ParseXml(&doc, text, file);
  const auto* root = doc.RootElement();
  if (std::string(root->Name()) != "opencv_storage") XmlFail(file, root, "expected <opencv_storage>");
  const auto c = XmlChildren(file, root, kOpenCvKeys);
  Pinhole p;
  p.width = XmlInt(file, XmlRequire(file, root, c, "image_width"));
  p.height = XmlInt(file, XmlRequire(file, root, c, "image_height"));
  bool fisheye = false;
  if (c.count("fisheye_model")) {
    const int flag = XmlInt(file, c.at("fisheye_model")[0]);
    if (flag != 0 && flag != 1) XmlFail(file, c.at("fisheye_model")[0], "expected 0 or 1");
    fisheye = flag == 1;
  }
  const auto* k = XmlRequire(file, root, c, "camera_matrix");
  int rows = 0, cols = 0;
  const std::vector<double> kv = XmlOpenCvMatrix(file, k, &rows, &cols);
  if (rows != 3 || cols != 3) XmlFail(file, k, "expected a 3x3 matrix");
  SetK(kv, &p, [&](const std::string& why) { XmlFail(file, k, why); });
  const auto* d = XmlRequire(file, root, c, "distortion_coefficients");
  const std::vector<double> dv = XmlOpenCvMatrix(file, d, &rows, &cols);
  if (rows != 1 && cols != 1 && !dv.empty()) XmlFail(file, d, "expected a row or column vector");
  (fisheye ? SetFisheyeDistortion : SetOpenCvDistortion)(
      dv, &p, [&](const std::string& why) { XmlFail(file, d, why); });
  return CameraOf(p, file);
}

constexpr const char* kVispWithout = "perspectiveProjWithoutDistortion";
constexpr const char* kVispWith = "perspectiveProjWithDistortion";
constexpr const char* kVispKannalaBrandt = "ProjWithKannalaBrandtDistortion";

Camera VispXmlCamera(std::string_view text, const std::string& file) {
  tinyxml2::XMLDocument doc;
  ParseXml(&doc, text, file);
  const auto* root = doc.RootElement();
  if (std::string(root->Name()) != "root") XmlFail(file, root, "expected <root> (vpXmlParserCamera)");
  const auto cams = XmlChildren(file, root, {"camera"}, {"camera"});
  if (!cams.count("camera")) XmlFail(file, root, "no <camera>");
  if (cams.at("camera").size() != 1) {
    XmlFail(file, root, "holds " + std::to_string(cams.at("camera").size()) +
                            " <camera> elements; expected one");
  }
  const auto* cam = cams.at("camera")[0];
  const auto c = XmlChildren(file, cam,
                             {"name", "image_width", "image_height", "subsampling_width",
                              "subsampling_height", "full_width", "full_height", "model",
                              "additional_information"},
                             {"model"});
  Pinhole p;
  p.width = XmlInt(file, XmlRequire(file, cam, c, "image_width"));
  p.height = XmlInt(file, XmlRequire(file, cam, c, "image_height"));
  for (const char* sub : {"subsampling_width", "subsampling_height"}) {
    if (c.count(sub)) {
      const int s = XmlInt(file, c.at(sub)[0]);
      if (s != 0 && s != 1) XmlFail(file, c.at(sub)[0], "subsampled cameras are not supported (must be 0 or 1)");
    }
  }
  // With distortion when the camera has both models (visp-calibrate-camera writes both).
  const tinyxml2::XMLElement* chosen = nullptr;
  bool chosen_with = false;
  for (const auto* m : c.count("model") ? c.at("model") : std::vector<const tinyxml2::XMLElement*>{}) {
    const auto mc = XmlChildren(file, m, {"type", "px", "py", "u0", "v0", "kud", "kdu", "k1", "k2",
                                          "k3", "k4", "k5"});
    const std::string type = XmlText(file, XmlRequire(file, m, mc, "type"));
    if (type == kVispKannalaBrandt) {
      XmlFail(file, m, "model " + type + " is not supported (perspectiveProjWithoutDistortion, "
                       "perspectiveProjWithDistortion)");
    }
    if (type != kVispWithout && type != kVispWith) XmlFail(file, m, "unknown model type '" + type + "'");
    const bool with = type == kVispWith;
    std::set<std::string> expected = {"type", "px", "py", "u0", "v0"};
    if (with) expected.insert({"kud", "kdu"});
    for (const auto& [name, list] : mc) {
      if (!expected.count(name)) XmlFail(file, list[0], "not a parameter of " + type);
    }
    for (const std::string& name : expected) XmlRequire(file, m, mc, name);
    if (chosen && chosen_with == with) XmlFail(file, m, "two models of type " + type);
    if (!chosen || with) {
      chosen = m;
      chosen_with = with;
      p.fx = XmlNumber(file, mc.at("px")[0]);
      p.fy = XmlNumber(file, mc.at("py")[0]);
      p.cx = XmlNumber(file, mc.at("u0")[0]);
      p.cy = XmlNumber(file, mc.at("v0")[0]);
      p.d = {};
      if (with) {
        p.d[0] = XmlNumber(file, mc.at("kud")[0]);
        XmlNumber(file, mc.at("kdu")[0]);
      }
    }
  }
  if (!chosen) XmlFail(file, cam, "missing <model>");
  return CameraOf(p, file);
}

// ---------------------------------------------------------------------------------------------
// Writers.

// cv::FileStorage's way of writing a double: %.16e (17 significant digits, exact round trip).
std::string CvDouble(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.16e", x);
  return buf;
}

std::string CvList(const std::vector<double>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + CvDouble(v[i]);
  return s;
}

std::vector<double> KRowMajor(const Pinhole& p) {
  return {p.fx, 0.0, p.cx, 0.0, p.fy, p.cy, 0.0, 0.0, 1.0};
}

// OpenCV's distortion vector of the camera: 5 (opencv), 8 or 12 (opencv-rational, 12 with a thin
// prism), 4 with fisheye_model 1 (cv::fisheye, as OpenCV's calibration sample writes it).
std::vector<double> OpenCvCoefficients(const Pinhole& p, CameraFormat format, const std::string& file) {
  switch (p.model) {
    case CameraModelId::kOpenCv: return {p.d.begin(), p.d.begin() + 5};
    case CameraModelId::kRational:
      return {p.d.begin(), p.d.begin() + (AllZero(p, 8, 12) ? 8 : 12)};
    case CameraModelId::kFisheye: return {p.d.begin(), p.d.begin() + 4};
    default: NoModel(p, format, file);
  }
}

std::string OpenCvYamlText(const Pinhole& p, const std::string& file) {
  const std::vector<double> d = OpenCvCoefficients(p, CameraFormat::kOpenCvYaml, file);
  std::string s = "%YAML:1.0\n---\n";
  s += "image_width: " + std::to_string(p.width) + "\n";
  s += "image_height: " + std::to_string(p.height) + "\n";
  if (p.model == CameraModelId::kFisheye) s += "fisheye_model: 1\n";
  s += "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " +
       CvList(KRowMajor(p), ", ") + " ]\n";
  s += "distortion_coefficients: !!opencv-matrix\n   rows: " + std::to_string(d.size()) +
       "\n   cols: 1\n   dt: d\n   data: [ " + CvList(d, ", ") + " ]\n";
  return s;
}

std::string OpenCvXmlText(const Pinhole& p, const std::string& file) {
  const std::vector<double> d = OpenCvCoefficients(p, CameraFormat::kOpenCvXml, file);
  std::string s = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  s += "<image_width>" + std::to_string(p.width) + "</image_width>\n";
  s += "<image_height>" + std::to_string(p.height) + "</image_height>\n";
  if (p.model == CameraModelId::kFisheye) s += "<fisheye_model>1</fisheye_model>\n";
  s += "<camera_matrix type_id=\"opencv-matrix\">\n  <rows>3</rows>\n  <cols>3</cols>\n  <dt>d</dt>\n"
       "  <data>\n    " + CvList(KRowMajor(p), " ") + "</data></camera_matrix>\n";
  s += "<distortion_coefficients type_id=\"opencv-matrix\">\n  <rows>" + std::to_string(d.size()) +
       "</rows>\n  <cols>1</cols>\n  <dt>d</dt>\n  <data>\n    " + CvList(d, " ") +
       "</data></distortion_coefficients>\n";
  s += "</opencv_storage>\n";
  return s;
}

std::string YamlList(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + G17(v[i]);
  return s + "]";
}

std::string RosYamlText(const Pinhole& p, const std::string& file) {
  const char* model = nullptr;
  std::vector<double> d;
  switch (p.model) {
    case CameraModelId::kOpenCv:
      model = "plumb_bob";
      d.assign(p.d.begin(), p.d.begin() + 5);
      break;
    case CameraModelId::kRational:
      if (!AllZero(p, 8, 12))
        CannotHold(file, CameraFormat::kRosYaml, "thin prism s1..s4 (rational_polynomial has 8 coefficients)");
      model = "rational_polynomial";
      d.assign(p.d.begin(), p.d.begin() + 8);
      break;
    case CameraModelId::kFisheye:
      model = "equidistant";
      d.assign(p.d.begin(), p.d.begin() + 4);
      break;
    default: NoModel(p, CameraFormat::kRosYaml, file);
  }
  const auto matrix = [](const char* name, int rows, int cols, const std::vector<double>& data) {
    return std::string(name) + ":\n  rows: " + std::to_string(rows) + "\n  cols: " +
           std::to_string(cols) + "\n  data: " + YamlList(data) + "\n";
  };
  std::string s;
  s += "image_width: " + std::to_string(p.width) + "\n";
  s += "image_height: " + std::to_string(p.height) + "\n";
  s += "camera_name: camera\n";
  s += matrix("camera_matrix", 3, 3, KRowMajor(p));
  s += std::string("distortion_model: ") + model + "\n";
  s += matrix("distortion_coefficients", 1, static_cast<int>(d.size()), d);
  s += matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  s += matrix("projection_matrix", 3, 4, {p.fx, 0, p.cx, 0, 0, p.fy, p.cy, 0, 0, 0, 1, 0});
  return s;
}

std::string KalibrYamlText(const Pinhole& p, const std::string& file) {
  const auto zero = [&](int i) { return p.d[i] == 0.0; };
  std::string projection = "pinhole", distortion = "none";
  std::vector<double> intrinsics = {p.fx, p.fy, p.cx, p.cy}, d;
  switch (p.model) {
    case CameraModelId::kOpenCv:
      if (!zero(4)) {
        CannotHold(file, CameraFormat::kKalibrYaml,
                   "k3 = " + G17(p.d[4]) + " (Kalibr's radtan has k1, k2, r1, r2 and no k3)");
      }
      if (!AllZero(p, 0, 4)) {
        distortion = "radtan";
        d.assign(p.d.begin(), p.d.begin() + 4);
      }
      break;
    case CameraModelId::kFisheye:
      distortion = "equidistant";
      d.assign(p.d.begin(), p.d.begin() + 4);
      break;
    case CameraModelId::kDoubleSphere:
    case CameraModelId::kEucm:
      projection = p.model == CameraModelId::kDoubleSphere ? "ds" : "eucm";
      intrinsics.insert(intrinsics.begin(), {p.d[0], p.d[1]});
      break;
    default: NoModel(p, CameraFormat::kKalibrYaml, file);
  }
  std::string s = "cam0:\n  camera_model: " + projection + "\n";
  s += "  intrinsics: " + YamlList(intrinsics) + "\n";
  s += "  distortion_model: " + distortion + "\n";
  s += "  distortion_coeffs: " + (d.empty() ? std::string("[]") : YamlList(d)) + "\n";
  s += "  resolution: [" + std::to_string(p.width) + ", " + std::to_string(p.height) + "]\n";
  return s;
}

std::string VispXmlText(const Pinhole& p, double kdu) {
  const bool with = p.d[0] != 0.0;
  std::string s = "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>Camera</name>\n";
  s += "    <image_width>" + std::to_string(p.width) + "</image_width>\n";
  s += "    <image_height>" + std::to_string(p.height) + "</image_height>\n";
  const auto model = [&](bool distortion) {
    std::string m = "    <model>\n      <type>" + std::string(distortion ? kVispWith : kVispWithout) +
                    "</type>\n";
    m += "      <px>" + G17(p.fx) + "</px>\n      <py>" + G17(p.fy) + "</py>\n";
    m += "      <u0>" + G17(p.cx) + "</u0>\n      <v0>" + G17(p.cy) + "</v0>\n";
    if (distortion) {
      m += "      <kud>" + G17(p.d[0]) + "</kud>\n      <kdu>" + G17(kdu) + "</kdu>\n";
    }
    return m + "    </model>\n";
  };
  s += model(with);
  s += "  </camera>\n</root>\n";
  return s;
}

}  // namespace

std::string_view CameraFormatName(CameraFormat format) {
  switch (format) {
    case CameraFormat::kJson: return "json";
    case CameraFormat::kOpenCvYaml: return "opencv-yaml";
    case CameraFormat::kOpenCvXml: return "opencv-xml";
    case CameraFormat::kRosYaml: return "ros";
    case CameraFormat::kVispXml: return "visp";
    case CameraFormat::kKalibrYaml: return "kalibr";
  }
  return "json";
}

std::optional<CameraFormat> CameraFormatFromName(std::string_view name) {
  for (CameraFormat f : {CameraFormat::kJson, CameraFormat::kOpenCvYaml, CameraFormat::kOpenCvXml,
                         CameraFormat::kRosYaml, CameraFormat::kVispXml, CameraFormat::kKalibrYaml}) {
    if (CameraFormatName(f) == name) return f;
  }
  return std::nullopt;
}

std::string CameraFormatNames() {
  std::string s;
  for (CameraFormat f : {CameraFormat::kJson, CameraFormat::kOpenCvYaml, CameraFormat::kOpenCvXml,
                         CameraFormat::kRosYaml, CameraFormat::kVispXml, CameraFormat::kKalibrYaml}) {
    s += (s.empty() ? "" : ", ") + std::string(CameraFormatName(f));
  }
  return s;
}

std::optional<CameraFormat> CameraFormatFromExtension(std::string_view path) {
  const auto ends = [&](std::string_view ext) {
    if (path.size() < ext.size()) return false;
    std::string tail(path.substr(path.size() - ext.size()));
    std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return std::tolower(c); });
    return tail == ext;
  };
  if (ends(".json")) return CameraFormat::kJson;
  if (ends(".yml") || ends(".yaml")) return CameraFormat::kOpenCvYaml;
  if (ends(".xml")) return CameraFormat::kOpenCvXml;
  return std::nullopt;
}

std::optional<CameraFormat> DetectCameraFormat(std::string_view text) {
  std::size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  if (i == text.size()) return std::nullopt;
  if (text[i] == '{') return CameraFormat::kJson;
  if (text[i] == '<') {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS || !doc.RootElement()) {
      return std::nullopt;
    }
    const std::string root = doc.RootElement()->Name();
    if (root == "opencv_storage") return CameraFormat::kOpenCvXml;
    if (root == "root") return CameraFormat::kVispXml;
    return std::nullopt;
  }
  if (text.substr(i, 6) == "%YAML:") return CameraFormat::kOpenCvYaml;
  YAML::Node node;
  try {
    node = LoadYaml(text.substr(i), "");
  } catch (const InputError&) {
    return std::nullopt;
  }
  if (!node.IsMap()) return std::nullopt;
  if (node["distortion_model"]) return CameraFormat::kRosYaml;
  if (node["cam0"]) return CameraFormat::kKalibrYaml;
  if (node["camera_matrix"]) return CameraFormat::kOpenCvYaml;
  return std::nullopt;
}

Camera CameraFromText(std::string_view text, CameraFormat format, const std::string& file) {
  switch (format) {
    case CameraFormat::kJson: {
      const nlohmann::json j = ParseJsonText(text, file);
      const JsonField root(j, file);
      root.RequireObject();
      return CameraFromJson(root.Has("camera") ? root["camera"] : root);
    }
    case CameraFormat::kOpenCvYaml: return OpenCvYamlCamera(text, file);
    case CameraFormat::kOpenCvXml: return OpenCvXmlCamera(text, file);
    case CameraFormat::kRosYaml: return RosYamlCamera(text, file);
    case CameraFormat::kVispXml: return VispXmlCamera(text, file);
    case CameraFormat::kKalibrYaml: return KalibrYamlCamera(text, file);
  }
  throw InputError(file + ": unknown camera format");
}

double VispKduFromK1(const Camera& camera) {
  const Pinhole p = PinholeOf(camera, CameraFormat::kVispXml, "");
  if (p.d[0] == 0.0) return 0.0;
  // x = xd (1 + kdu rd^2) fitted to the exact inverse: kdu = sum rd^2 xd.(x - xd) / sum rd^4 |xd|^2.
  double num = 0.0, den = 0.0;
  constexpr int kGrid = 33;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector2d pixel((p.width - 1) * i / double(kGrid - 1),
                                  (p.height - 1) * j / double(kGrid - 1));
      const auto m = camera.NormalizedFromImage(pixel);
      if (!m) continue;
      const Eigen::Vector2d md((pixel.x() - p.cx) / p.fx, (pixel.y() - p.cy) / p.fy);
      const double rd2 = md.squaredNorm();
      num += rd2 * md.dot(*m - md);
      den += rd2 * rd2 * md.squaredNorm();
    }
  }
  return den > 0.0 ? num / den : 0.0;
}

std::string CameraToText(const Camera& camera, CameraFormat format, const std::string& file) {
  if (format == CameraFormat::kJson) return CameraToJson(camera).dump(2) + "\n";
  const Pinhole p = PinholeOf(camera, format, file);
  switch (format) {
    case CameraFormat::kOpenCvYaml: return OpenCvYamlText(p, file);
    case CameraFormat::kOpenCvXml: return OpenCvXmlText(p, file);
    case CameraFormat::kRosYaml: return RosYamlText(p, file);
    case CameraFormat::kVispXml:
      if (p.model != CameraModelId::kOpenCv) NoModel(p, format, file);
      RequireZero(p, {1, 2, 3, 4}, format, file,
                  "ViSP's perspectiveProjWithDistortion has one radial term, kud = k1");
      return VispXmlText(p, VispKduFromK1(camera));
    case CameraFormat::kKalibrYaml: return KalibrYamlText(p, file);
    case CameraFormat::kJson: break;
  }
  return CameraToJson(camera).dump(2) + "\n";
}

Camera ReadCameraFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  // A camera file is a few kilobytes; refuse anything far larger before reading it.
  constexpr std::streamoff kMaxBytes = 1 << 20;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot read");
  if (size > kMaxBytes) {
    throw InputError(path + ": " + std::to_string(size) + " bytes is too large for a camera file (at most " +
                     std::to_string(kMaxBytes) + ")");
  }
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  if (!in) throw InputError(path + ": cannot read");
  const auto format = DetectCameraFormat(text);
  if (!format) {
    throw InputError(path + ": not a camera file of a known format (" + CameraFormatNames() + ")");
  }
  if (*format == CameraFormat::kJson) return ReadCamera(path);
  return CameraFromText(text, *format, path);
}

}  // namespace eyeinhand
