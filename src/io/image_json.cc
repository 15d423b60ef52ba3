#include "eyeinhand/io/image_json.h"

#include <algorithm>
#include <cmath>

#include "eyeinhand/io/observations_json.h"

namespace eyeinhand {

using json = nlohmann::json;

DiskGridTarget TargetFromJson(const JsonField& root) {
  root.AllowOnly({"type", "rows", "cols", "pitch", "radius", "origin", "stage_z", "units"}, "target");
  if (auto type = root.Find("type")) {
    const std::string name = type->String();
    if (name != "disks") type->Fail("this command needs a \"disks\" target, not \"" + name + "\"");
  }
  DiskGridTarget t;
  t.rows = root["rows"].Int();
  if (t.rows < 1 || t.rows > 1000) root["rows"].Fail("expected an integer in [1, 1000]");
  t.cols = root["cols"].Int();
  if (t.cols < 1 || t.cols > 1000) root["cols"].Fail("expected an integer in [1, 1000]");
  if (t.rows * t.cols > kMaxTargetDisks)
    root.Fail("rows x cols = " + std::to_string(t.rows * t.cols) + " disks, more than the limit of " +
              std::to_string(kMaxTargetDisks));
  t.pitch = root["pitch"].Number();
  if (!(t.pitch > 0.0)) root["pitch"].Fail("expected a positive number");
  t.radius = root["radius"].Number();
  if (!(t.radius > 0.0) || !(2.0 * t.radius < t.pitch))
    root["radius"].Fail("expected 0 < radius < pitch / 2 (pitch " + std::to_string(t.pitch) + ")");
  if (auto o = root.Find("origin")) t.origin = o->Vector<2>();
  if (auto z = root.Find("stage_z")) {
    if (z->IsArray() && z->Size() > kMaxTargetStages)
      z->Fail("more than " + std::to_string(kMaxTargetStages) + " stage positions");
    t.stage_z = z->Numbers(1);
  }
  if (auto u = root.Find("units")) u->NonEmptyString();
  return t;
}

bool TargetIsAprilGrid(const JsonField& root) {
  if (!root.json().is_object()) return false;
  const auto type = root.Find("type");
  return type && type->String() == "aprilgrid";
}

AprilGridTarget AprilGridTargetFromJson(const JsonField& root) {
  root.AllowOnly({"type", "tagRows", "tagCols", "tagSize", "tagSpacing", "units"}, "an aprilgrid target");
  AprilGridTarget t;
  t.tag_rows = root["tagRows"].Int();
  t.tag_cols = root["tagCols"].Int();
  t.tag_size = root["tagSize"].Number();
  t.tag_spacing = root["tagSpacing"].Number();
  if (auto u = root.Find("units")) u->NonEmptyString();
  std::string why;
  if (!t.IsValid(&why)) root.Fail(why);
  return t;
}

bool TargetIsCirclesAsymmetric(const JsonField& root) {
  if (!root.json().is_object()) return false;
  const auto type = root.Find("type");
  return type && type->String() == "circles-asymmetric";
}

AsymmetricCircleGridTarget CirclesAsymmetricTargetFromJson(const JsonField& root) {
  root.AllowOnly({"type", "rows", "cols", "spacing", "radius", "units"}, "a circles-asymmetric target");
  AsymmetricCircleGridTarget t;
  t.rows = root["rows"].Int();
  t.cols = root["cols"].Int();
  t.spacing = root["spacing"].Number();
  t.radius = root["radius"].Number();
  if (auto u = root.Find("units")) u->NonEmptyString();
  std::string why;
  if (!t.IsValid(&why)) root.Fail(why);
  return t;
}

TargetSpec TargetSpecFromJson(const JsonField& root) {
  root.RequireObject();
  TargetSpec spec;
  std::string type = "disks";
  if (auto f = root.Find("type")) type = f->String();
  if (type == "disks") {
    spec.disks = TargetFromJson(root);
    if (auto u = root.Find("units")) spec.units = u->NonEmptyString();
    return spec;
  }
  if (type != "chessboard") root["type"].Fail("expected \"disks\" or \"chessboard\", got \"" + type + "\"");
  root.AllowOnly({"type", "rows", "cols", "square", "units"}, "a chessboard target");
  spec.type = TargetSpec::Type::kChessboard;
  ChessboardTarget& t = spec.chessboard;
  t.rows = root["rows"].Int();
  if (t.rows < 2 || t.rows > 1000) root["rows"].Fail("expected an integer in [2, 1000] (inner corners)");
  t.cols = root["cols"].Int();
  if (t.cols < 2 || t.cols > 1000) root["cols"].Fail("expected an integer in [2, 1000] (inner corners)");
  t.square = root["square"].Number();
  if (!(t.square > 0.0)) root["square"].Fail("expected a positive number");
  if (auto u = root.Find("units")) spec.units = u->NonEmptyString();
  return spec;
}

TargetSpec ReadTargetSpec(const std::string& path) {
  const JsonDocument doc = ReadJsonFile(path);
  return TargetSpecFromJson(JsonField(doc.json, doc.file));
}

json ChessboardTargetToJson(const ChessboardTarget& t, const std::string& units) {
  return {{"type", "chessboard"}, {"rows", t.rows}, {"cols", t.cols}, {"square", t.square}, {"units", units}};
}

json ChessboardDetectionToJson(const ChessboardDetection& d, const ChessboardTarget& t) {
  json j = {{"type", "chessboard"},
            {"status", std::string(StatusName(d.status))},
            {"found", static_cast<int>(d.corners.size())},
            {"expected", t.NumCorners()},
            {"candidates", d.candidates}};
  if (!d.IsUsable()) {
    j["reason"] = d.message;
    return j;
  }
  std::vector<double> contrast, width;
  for (const auto& c : d.corners) {
    contrast.push_back(c.contrast);
    width.push_back(c.edge_width);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  int unrefined = 0;
  for (const auto& c : d.corners) unrefined += !c.refined;
  j["partial"] = d.partial;
  j["grid"] = {{"rows", d.grid_rows}, {"cols", d.grid_cols}};
  j["ambiguous"] = d.ambiguous;
  if (d.ambiguous)
    j["ambiguity"] = "the board looks the same after a " + std::string(t.AmbiguousLabellings() == 4 ? "quarter" : "half") +
                     " turn: corner (0, 0) was put nearest the image's top-left; use a board with rows + cols odd";
  j["quality"] = {{"median_sd_px", d.median_sd_px},
                  {"max_sd_px", d.max_sd_px},
                  {"median_contrast", median(contrast)},
                  {"median_edge_width_px", median(width)},
                  {"unrefined", unrefined}};
  return j;
}

DiskGridTarget ReadTarget(const std::string& path) {
  const JsonDocument doc = ReadJsonFile(path);
  return TargetFromJson(JsonField(doc.json, doc.file));
}

json TargetToJson(const DiskGridTarget& t, const std::string& units) {
  return {{"rows", t.rows},     {"cols", t.cols},
          {"pitch", t.pitch},   {"radius", t.radius},
          {"origin", {t.origin.x(), t.origin.y()}}, {"stage_z", t.stage_z},
          {"units", units}};
}

json RenderTruthToJson(const RenderResult& render, const Camera& camera, const Rigid3& cam_from_object,
                       const DiskGridTarget& target, int stage, const RenderOptions& o,
                       const std::string& image_name) {
  json disks = json::array();
  for (const RenderedDisk& d : render.disks) {
    json e = {{"row", d.row}, {"col", d.col}, {"object", {d.object.x(), d.object.y(), d.object.z()}},
              {"inside", d.inside}, {"in_front", d.in_front}};
    if (d.in_front) {
      e["centre"] = {d.centre_px.x(), d.centre_px.y()};
      e["area_centroid"] = {d.centroid_px.x(), d.centroid_px.y()};
      e["area_px"] = d.area_px;
    }
    disks.push_back(e);
  }
  return {{"image", image_name},
          {"image_size", {render.image.width, render.image.height}},
          {"stage", stage},
          {"camera", CameraToJson(camera)},
          {"pose", PoseToJson(cam_from_object)},
          {"target", TargetToJson(target)},
          {"options",
           {{"bit_depth", o.bit_depth},
            {"background", o.background},
            {"disk", o.disk},
            {"gradient", {o.gradient.x(), o.gradient.y()}},
            {"blur_sigma_px", o.blur_sigma_px},
            {"noise_sigma", o.noise_sigma},
            {"seed", o.seed}}},
          {"disks", disks}};
}

json DetectionToJson(const DiskGridDetection& d) {
  json missing = json::array(), rejected = json::array();
  for (const auto& [r, c] : d.Missing()) missing.push_back({r, c});
  for (const DetectedBlob& b : d.blobs)
    if (!b.accepted)
      rejected.push_back({{"centroid", {b.centroid.x(), b.centroid.y()}}, {"area_px", b.area_px},
                          {"reason", b.reject_reason}});
  return {{"status", std::string(StatusName(d.status))},
          {"message", d.message},
          {"threshold", d.threshold},
          {"found", d.num_found},
          {"missing", missing},
          {"rejected", rejected}};
}

}  // namespace eyeinhand
