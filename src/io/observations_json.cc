#include "eyeinhand/io/observations_json.h"

#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

#include "eyeinhand/util/error.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {
namespace {

using json = nlohmann::json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

void ReadImageSize(const JsonField& root, int* width, int* height) {
  const JsonField size = root["image_size"];
  const std::string expected = "expected 2 positive integers [width, height]";
  if (!size.IsArray() || size.Size() != 2) size.Fail(expected);
  for (int i = 0; i < 2; ++i) {
    const JsonField e = size[i];
    if (!e.json().is_number()) size.Fail(expected);
    const double x = e.json().get<double>();
    if (!(x >= 1.0) || x != std::floor(x) || x > 1e6) size.Fail(expected);
  }
  *width = size[0].Int();
  *height = size[1].Int();
}

json ImageSizeJson(int width, int height) { return json::array({width, height}); }

}  // namespace

int Observations::NumPoints() const {
  int n = 0;
  for (const View& v : views) n += static_cast<int>(v.points.size());
  return n;
}

namespace {

// One OBS.json point, without the image bounds (image_size may come later in the file).
PointObservation PointFromJson(const JsonField& p) {
  p.AllowOnly({"object", "image", "image_cov"}, "a point");
  PointObservation point;
  point.object = p["object"].Vector<3>();
  point.image = p["image"].Vector<2>();
  if (auto cov = p.Find("image_cov")) {
    const Eigen::Vector3d c = cov->Vector<3>();  // [sxx, sxy, syy]
    if (!(c[0] > 0.0 && c[2] > 0.0 && c[0] * c[2] > c[1] * c[1]))
      cov->Fail("expected [sxx, sxy, syy] of a positive definite covariance (px^2)");
    point.image_cov << c[0], c[1], c[1], c[2];
  }
  return point;
}

// The codec over a document whose point arrays were read by the stream into `streamed` (one
// entry a view, by index) or, when it is null, are in the document.
Observations ObservationsFromDocument(const JsonField& root,
                                      std::vector<std::vector<PointObservation>>* streamed) {
  root.AllowOnly({"image_size", "views"}, "observations");
  Observations obs;
  ReadImageSize(root, &obs.width, &obs.height);
  const JsonField views = root["views"];
  views.RequireArray();
  if (views.Size() == 0) views.Fail("no views (expected at least one)");
  std::map<std::string, std::size_t> name_index;
  for (std::size_t i = 0; i < views.Size(); ++i) {
    const JsonField v = views[i];
    v.AllowOnly({"name", "points"}, "a view");
    View view;
    if (auto name = v.Find("name")) {
      view.name = name->NonEmptyString();
    } else {
      view.name = "view" + std::to_string(i);
    }
    if (auto [it, inserted] = name_index.emplace(view.name, i); !inserted) {
      (v.Has("name") ? v["name"] : v)
          .Fail("duplicate view name '" + view.name + "' (also views[" + std::to_string(it->second) +
                "])");
    }
    const JsonField points = v["points"];
    points.RequireArray();
    const std::size_t num_points =
        streamed == nullptr ? points.Size() : i < streamed->size() ? (*streamed)[i].size() : 0;
    if (num_points < static_cast<std::size_t>(kMinPointsPerView)) {
      points.Fail("view '" + view.name + "' has " + std::to_string(num_points) + " points, at least " +
                  std::to_string(kMinPointsPerView) + " are needed");
    }
    if (streamed != nullptr) {
      view.points = std::move((*streamed)[i]);
      view.points.shrink_to_fit();  // the last view's (the others were trimmed as the next began)
    } else {
      view.points.reserve(points.Size());
      for (std::size_t k = 0; k < points.Size(); ++k) view.points.push_back(PointFromJson(points[k]));
    }
    for (std::size_t k = 0; k < view.points.size(); ++k) {
      const double u = view.points[k].image.x(), w = view.points[k].image.y();
      if (u < -1.0 || u > obs.width || w < -1.0 || w > obs.height) {
        throw InputError(FieldMessage(
            root.file(), points.path() + "[" + std::to_string(k) + "].image",
            "(" + Num(u) + ", " + Num(w) + ") is outside the " + std::to_string(obs.width) + "x" +
                std::to_string(obs.height) + " image (accepted: -1 <= u <= " + std::to_string(obs.width) +
                ", -1 <= v <= " + std::to_string(obs.height) + ")"));
      }
    }
    obs.views.push_back(std::move(view));
  }
  return obs;
}

}  // namespace

Observations ObservationsFromJson(const JsonField& root) { return ObservationsFromDocument(root, nullptr); }

Observations ReadObservations(const std::string& path) {
  // The point arrays are streamed into their views' vectors (the bulk of a large file); each
  // view's vector is trimmed when the next view's points start.
  std::vector<std::vector<PointObservation>> streamed;
  JsonArrayStream stream;
  stream.path = {"views", "*", "points"};
  stream.element = [&](const JsonField& p, const std::vector<std::size_t>& outer) {
    const std::size_t view = outer[0];
    if (view >= streamed.size()) {
      if (!streamed.empty()) streamed.back().shrink_to_fit();
      streamed.resize(view + 1);
    }
    streamed[view].push_back(PointFromJson(p));
  };
  const JsonDocument doc = ReadJsonFile(path, stream);
  return ObservationsFromDocument(JsonField(doc.json, doc.file), &streamed);
}

json ObservationsToJson(const Observations& observations) {
  json views = json::array();
  for (const View& v : observations.views) {
    json points = json::array();
    for (const PointObservation& p : v.points) {
      json e = {{"object", JsonArray(p.object)}, {"image", JsonArray(p.image)}};
      if (!p.image_cov.isZero())
        e["image_cov"] = {p.image_cov(0, 0), p.image_cov(0, 1), p.image_cov(1, 1)};
      points.push_back(std::move(e));
    }
    views.push_back({{"name", v.name}, {"points", std::move(points)}});
  }
  return {{"image_size", ImageSizeJson(observations.width, observations.height)},
          {"views", std::move(views)}};
}

Camera CameraFromJson(const JsonField& camera) {
  camera.RequireObject();
  const JsonField model_field = camera["model"];
  const std::string model_name = model_field.String();
  const auto model = CameraModelFromName(model_name);
  if (!model)
    model_field.Fail("unknown camera model '" + model_name + "' (expected one of " +
                     CameraModelNameList() + ")");
  int width = 0, height = 0;
  ReadImageSize(camera, &width, &height);
  const auto names = CameraParamNames(*model);
  // A parameter of another model is a mistake (e.g. "kd" in an opencv camera), reported as such.
  for (CameraModelId other : kAllCameraModels) {
    if (other == *model) continue;
    for (std::string_view n : CameraParamNames(other)) {
      if (!camera.Has(n)) continue;
      bool shared = false;
      for (std::string_view m : names) shared |= m == n;
      if (!shared) {
        camera[n].Fail("not a parameter of model " + model_name + " (its parameters: " + [&] {
          std::string list;
          for (std::string_view m : names) list += (list.empty() ? "" : ", ") + std::string(m);
          return list;
        }() + ")");
      }
    }
  }
  std::vector<std::string> known = {"model", "image_size"};
  for (std::string_view n : names) known.emplace_back(n);
  camera.AllowOnly(known, "camera");
  std::vector<double> params(names.size(), 0.0);
  for (std::size_t i = 0; i < names.size(); ++i) {
    // fx, fy, cx, cy and the parameters of the wide-angle models are required; distortion,
    // skew and thin prism default to 0.
    const bool required = i < 4 || *model == CameraModelId::kFisheye ||
                          *model == CameraModelId::kDoubleSphere || *model == CameraModelId::kEucm;
    if (required || camera.Has(names[i])) params[i] = camera[names[i]].Number();
  }
  Camera cam(*model, width, height, std::move(params));
  std::string why;
  if (!cam.IsValid(&why)) camera.Fail("invalid camera: " + why);
  return cam;
}

json CameraToJson(const Camera& camera) {
  json j;
  j["model"] = std::string(CameraModelName(camera.model()));
  const auto names = camera.ParamNames();
  for (int i = 0; i < camera.NumParams(); ++i) j[std::string(names[i])] = JsonNumber(camera.params()[i]);
  j["image_size"] = ImageSizeJson(camera.width(), camera.height());
  return j;
}

Camera ReadCamera(const std::string& path) {
  const JsonDocument doc = ReadJsonFile(path);
  const JsonField root(doc.json, doc.file);
  root.RequireObject();
  if (root.Has("camera")) return CameraFromJson(root["camera"]);
  return CameraFromJson(root);
}

Rigid3 PoseFromJson(const JsonField& pose) {
  // A pose, or a POSE.json / RESULT.json view that `pose` and `calibrate` write around one (their
  // other keys, and only those, are accepted beside it).
  pose.AllowOnly({"rotation_vector_deg", "translation", "cam_from_object", "views", "num_points", "c2", "rms_px",
                  "max_px", "linear_only", "camera", "observations", "name", "stddev", "sigma_px", "iterations",
                  "status", "message", "residuals_px"},
                 "pose");
  if (pose.Has("rotation_vector_deg") || pose.Has("translation")) {
    const Eigen::Vector3d r_deg = pose["rotation_vector_deg"].Vector<3>();
    const Eigen::Vector3d t = pose["translation"].Vector<3>();
    return Rigid3::FromRotationVector(r_deg / kDegPerRad, t);
  }
  if (pose.Has("cam_from_object")) return RigidFromJson(pose["cam_from_object"]);
  pose.Fail("missing 'rotation_vector_deg' and 'translation' (or 'cam_from_object')");
}

json PoseToJson(const Rigid3& cam_from_object) {
  return {{"rotation_vector_deg", JsonArray(cam_from_object.RotationVector() * kDegPerRad)},
          {"translation", JsonArray(cam_from_object.translation)},
          {"cam_from_object", JsonMatrix(cam_from_object.ToMatrix())}};
}

std::string DescribePointBehindCamera(const View& view, const Rigid3& cam_from_object) {
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    const double z = (cam_from_object * view.points[i].object).z();
    if (!(z > 0.0)) {
      return "point " + std::to_string(i) + " (of " + std::to_string(view.points.size()) +
             ") is behind the camera (z = " + Num(z) + ")";
    }
  }
  return "";
}

namespace {

json PoseStddevJson(const Vector6d& sd) {
  return {{"rotation_vector_deg", JsonArray(sd.head<3>() * kDegPerRad)},
          {"translation", JsonArray(sd.tail<3>())}};
}

}  // namespace

json CalibrationResultToJson(const CalibrationResult& result, const CalibrationOptions& options) {
  json j;
  j["camera"] = CameraToJson(result.camera);
  const auto names = result.camera.ParamNames();
  json sd = json::object();
  for (int i = 0; i < result.camera.NumParams(); ++i) {
    sd[std::string(names[i])] =
        i < static_cast<int>(result.stddev.size()) ? JsonNumber(result.stddev[i]) : json(nullptr);
  }
  j["stddev"] = std::move(sd);
  if (result.covariance.rows() == result.camera.NumParams() &&
      result.covariance.cols() == result.camera.NumParams()) {
    json cov_names = json::array();
    for (std::string_view n : names) cov_names.push_back(std::string(n));
    j["covariance"] = {{"parameters", std::move(cov_names)}, {"matrix", JsonMatrix(result.covariance)}};
  }
  json views = json::array();
  for (const ViewCalibration& v : result.views) {
    json jv = PoseToJson(v.cam_from_object);
    jv["name"] = v.name;
    jv["num_points"] = v.num_points;
    jv["rms_px"] = JsonNumber(v.rms_px);
    jv["max_px"] = JsonNumber(v.max_px);
    jv["stddev"] = PoseStddevJson(v.pose_stddev);
    views.push_back(std::move(jv));
  }
  j["views"] = std::move(views);
  j["num_points"] = result.num_points;
  j["num_free_params"] = result.num_free_params;
  j["rms_px"] = JsonNumber(result.rms_px);
  j["max_px"] = JsonNumber(result.max_px);
  j["c2"] = JsonNumber(result.c2);
  j["sigma_px"] = JsonNumber(result.sigma_px);
  j["dof"] = result.dof;
  j["iterations"] = result.iterations;
  j["status"] = std::string(StatusName(result.status));
  j["message"] = result.message;
  json fixed = json::object();
  for (const auto& [name, value] : options.fixed) {
    const int index = result.camera.ParamIndex(name);
    fixed[name] = index >= 0 ? JsonNumber(result.camera.params()[index])
                             : JsonNumber(value.value_or(std::nan("")));
  }
  j["fixed"] = std::move(fixed);
  j["equal_focal"] = options.equal_focal;
  j["linear_only"] = result.linear_only;
  j["nearly_undetermined"] = result.nearly_undetermined;
  j["remaining_decrease_c2"] = JsonNumber(result.remaining_decrease_c2);
  return j;
}

json CalibrationResultToJson(const CalibrationResult& result, const CalibrationOptions& options,
                             std::span<const View> views) {
  return CalibrationResultToJson(result, options, views, ResultProjectionUncertainty(result, views));
}

ProjectionUncertaintyGrid ResultProjectionUncertainty(const CalibrationResult& result,
                                                      std::span<const View> views, double distance) {
  if (distance == 0.0) distance = MedianViewDistance(result, views);
  return ProjectionUncertaintyOverImage(result, distance, kResultUncertaintyGridCols, /*rows=*/0);
}

json ProjectionUncertaintyToJson(const ProjectionUncertaintyGrid& g) {
  json pixels = json::array(), sd = json::array();
  for (std::size_t k = 0; k < g.pixels.size(); ++k) {
    pixels.push_back({JsonNumber(g.pixels[k].x()), JsonNumber(g.pixels[k].y())});
    sd.push_back(JsonNumber(g.sd_px[k]));
  }
  return {{"distance", JsonNumber(g.distance)},  // null at infinity
          {"at_infinity", std::isinf(g.distance)},
          {"grid", {{"cols", g.cols}, {"rows", g.rows}, {"pixels", std::move(pixels)}, {"sd_px", std::move(sd)}}},
          {"median_sd_px", JsonNumber(g.median_sd_px)},
          {"worst_sd_px", JsonNumber(g.worst_sd_px)},
          {"worst_pixel", {JsonNumber(g.worst_pixel.x()), JsonNumber(g.worst_pixel.y())}}};
}

json CalibrationResultToJson(const CalibrationResult& result, const CalibrationOptions& options,
                             std::span<const View> views, const ProjectionUncertaintyGrid& uncertainty) {
  EYEINHAND_CHECK(views.size() == result.views.size(), "one view per calibrated view");
  json j = CalibrationResultToJson(result, options);
  for (std::size_t i = 0; i < views.size(); ++i) {
    EYEINHAND_CHECK(views[i].name == result.views[i].name, "the views the result was calibrated on, in order");
    const Rigid3& cam_from_object = result.views[i].cam_from_object;
    json points = json::array();
    for (const PointObservation& p : views[i].points) {
      Eigen::Vector2d modelled;
      const bool in_front = result.camera.Project(cam_from_object * p.object, &modelled);
      const Eigen::Vector2d r = p.image - modelled;
      points.push_back({JsonNumber(p.image.x()), JsonNumber(p.image.y()), in_front ? JsonNumber(r.x()) : json(nullptr),
                        in_front ? JsonNumber(r.y()) : json(nullptr)});
    }
    j["views"][i]["residuals_px"] = std::move(points);
  }
  if (uncertainty.IsUsable()) j["projection_uncertainty"] = ProjectionUncertaintyToJson(uncertainty);
  return j;
}

json PoseResultToJson(std::span<const View> views, std::span<const PoseResult> poses,
                      const PoseOptions& options) {
  EYEINHAND_CHECK(views.size() == poses.size(), "one pose per view");
  json j;
  json jviews = json::array();
  double c2 = 0.0, max_px = 0.0;
  int num_points = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const PoseResult& p = poses[i];
    json jv = PoseToJson(p.cam_from_object);
    jv["name"] = views[i].name;
    jv["num_points"] = static_cast<int>(views[i].points.size());
    jv["rms_px"] = JsonNumber(p.rms_px);
    jv["max_px"] = JsonNumber(p.max_px);
    jv["sigma_px"] = JsonNumber(p.sigma_px);
    jv["c2"] = JsonNumber(p.c2);
    jv["iterations"] = p.iterations;
    jv["status"] = std::string(StatusName(p.status));
    jv["message"] = p.message;
    jv["stddev"] = PoseStddevJson(p.stddev);
    jviews.push_back(std::move(jv));
    c2 += p.c2;
    max_px = std::max(max_px, p.max_px);
    num_points += static_cast<int>(views[i].points.size());
  }
  if (views.size() == 1) {
    const json single = PoseToJson(poses[0].cam_from_object);
    for (auto it = single.begin(); it != single.end(); ++it) j[it.key()] = it.value();
  }
  j["views"] = std::move(jviews);
  j["num_points"] = num_points;
  j["c2"] = JsonNumber(c2);
  j["rms_px"] = JsonNumber(num_points > 0 ? std::sqrt(c2 / num_points) : 0.0);
  j["max_px"] = JsonNumber(max_px);
  j["linear_only"] = options.linear_only;
  return j;
}

}  // namespace eyeinhand
