// Python bindings: `import eyeinhand` (docs/python.md). numpy arrays in and out; results are the
// dicts of the same JSON the command-line tool writes (RESULT.json, POSE.json, X.json, ...), made
// by the library's own JSON codecs. Bad input raises eyeinhand.InputError (a ValueError) with the
// library's one-line message; a failed calibration raises eyeinhand.CalibrationError.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <ctime>
#include <optional>
#include <nlohmann/json.hpp>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/handeye/validation.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/image/render.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/image_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/io/urdf_robot.h"
#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/util/error.h"

namespace py = pybind11;
using namespace eyeinhand;

namespace {

using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

struct CalibrationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// No inverse-kinematics solution for a pose (Status::kUnreachable and kin).
struct UnreachableError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Python object <-> nlohmann::json through the json module (exact: doubles as repr).
py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}
nlohmann::json FromPython(const py::object& o, const char* what) {
  const std::string text = py::cast<std::string>(py::module_::import("json").attr("dumps")(o));
  return ParseJsonText(text, what);
}

View MakeView(const Points3& object, const Points2& image, const std::string& name) {
  if (object.rows() != image.rows()) {
    throw InputError(name + ": " + std::to_string(object.rows()) + " object points but " +
                     std::to_string(image.rows()) + " image points");
  }
  View v;
  v.name = name;
  for (Eigen::Index i = 0; i < object.rows(); ++i) {
    if (!object.row(i).allFinite() || !image.row(i).allFinite()) {
      throw InputError(name + ": point " + std::to_string(i) + " is not finite");
    }
    v.points.push_back({object.row(i).transpose(), image.row(i).transpose()});
  }
  return v;
}

std::vector<View> MakeViews(const std::vector<std::pair<Points3, Points2>>& views) {
  std::vector<View> out;
  for (std::size_t i = 0; i < views.size(); ++i) {
    out.push_back(MakeView(views[i].first, views[i].second, "view" + std::to_string(i)));
  }
  return out;
}

CalibrationOptions MakeCalibrationOptions(const std::string& model,
                                          const std::map<std::string, std::optional<double>>& fix, bool equal_focal) {
  const auto id = CameraModelFromName(model);
  if (!id) throw InputError("model '" + model + "': unknown camera model");
  CalibrationOptions options;
  options.model = *id;
  options.fixed = fix;
  options.equal_focal = equal_focal;
  std::string why;
  if (!options.IsValid(&why)) throw InputError(OneLine(why));
  return options;
}

CalibrationResult RunCalibration(const std::vector<View>& views, int width, int height,
                                 const CalibrationOptions& options) {
  CalibrationResult r = CalibrateCamera(views, width, height, options);
  if (!r.IsUsable()) {
    if (r.status == Status::kInvalidInput) throw InputError(OneLine(r.message));
    throw CalibrationError(std::string(StatusName(r.status)) + ": " + OneLine(r.message));
  }
  return r;
}

// calibrate()'s result: the library's CalibrationResult as attributes (no copy into Python objects
// until asked), and to_dict() for the RESULT.json content.
struct Calibration {
  CalibrationResult result;
  CalibrationOptions options;
  std::vector<View> views;  // the views calibrated on (RESULT.json's residuals_px)
  // RESULT.json, built on the first to_dict() or [key] (its projection uncertainty grid is the
  // costly part) and kept: the result does not change.
  const nlohmann::json& Json() const {
    if (!json) json = CalibrationResultToJson(result, options, views);
    return *json;
  }
  mutable std::optional<nlohmann::json> json;
};

Calibration Calibrate(const std::vector<std::pair<Points3, Points2>>& views, int width, int height,
                      const std::string& model, const std::map<std::string, std::optional<double>>& fix,
                      bool equal_focal) {
  Calibration c;
  c.options = MakeCalibrationOptions(model, fix, equal_focal);
  c.views = MakeViews(views);
  py::gil_scoped_release release;
  c.result = RunCalibration(c.views, width, height, c.options);
  return c;
}

Rigid3 RigidFromMatrix(const Eigen::Matrix4d& m) {
  if (!m.allFinite() || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() != 0.0) {
    throw InputError("expected a 4x4 rigid transform with last row 0 0 0 1");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    throw InputError("the rotation block of the 4x4 transform is not a rotation (to 1e-6)");
  }
  return Rigid3::FromMatrix(m);
}

// The robot model with its closed-form inverse (built on first use: only 6R arms have one).
struct Robot {
  RobotModel model;
  mutable std::shared_ptr<const InverseKinematicsResult> ik;

  const InverseKinematics& Ik() const {
    if (!ik) ik = std::make_shared<const InverseKinematicsResult>(InverseKinematics::Create(model));
    if (!ik->IsUsable()) throw InputError("robot " + model.name() + ": no closed-form inverse: " + OneLine(ik->message));
    return *ik->solver;
  }
  // Joint readings (radians for revolute joints, length units for prismatic ones).
  Eigen::VectorXd Readings(const Eigen::Ref<const Eigen::VectorXd>& q, const char* what) const {
    if (q.size() != model.num_joints())
      throw InputError(std::string(what) + ": robot " + model.name() + " has " + std::to_string(model.num_joints()) +
                       " joints, got " + std::to_string(q.size()) + " values");
    if (!q.allFinite()) throw InputError(std::string(what) + ": joint values must be finite");
    return q;
  }
};

using JointRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

py::array_t<double> StackMatrices(const std::vector<Eigen::Matrix4d>& ms) {
  py::array_t<double> a({static_cast<py::ssize_t>(ms.size()), py::ssize_t{4}, py::ssize_t{4}});
  double* out = a.mutable_data();
  for (const Eigen::Matrix4d& m : ms)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) *out++ = m(r, c);
  return a;
}

Robot RobotFromUrdf(const std::string& xml, const std::string& file, const std::string& base_link,
                    const std::string& tip_link, double length_scale, bool is_path) {
  UrdfChainOptions o;
  o.base_link = base_link;
  o.tip_link = tip_link;
  o.length_scale = length_scale;
  std::string why;
  if (!o.IsValid(&why)) throw InputError(file + ": " + OneLine(why));
  return Robot{is_path ? ReadUrdfRobot(file, o) : RobotFromUrdfString(xml, file, o), nullptr};
}

py::array_t<uint16_t> ImageToNumpy(const GrayImage& image) {
  py::array_t<uint16_t> a({image.height, image.width});
  std::copy(image.pixels.begin(), image.pixels.end(), a.mutable_data());
  return a;
}

}  // namespace

PYBIND11_MODULE(eyeinhand, m) {
  m.doc() = "eyeinhand: calibrate a camera carried by a robot arm (after INRIA RR-0994)";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<CalibrationError> calibration_error(m, "CalibrationError", PyExc_RuntimeError);
  static py::exception<UnreachableError> unreachable_error(m, "UnreachableError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const CalibrationError& e) {
      PyErr_SetString(calibration_error.ptr(), e.what());
    } catch (const UnreachableError& e) {
      PyErr_SetString(unreachable_error.ptr(), e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<Camera>(m, "Camera", "A camera: model ('rr0994', 'opencv', 'opencv-rational', 'fisheye', 'double-sphere', 'eucm'), image size, parameters")
      .def(py::init([](const std::string& model, int width, int height, std::vector<double> params) {
             const auto id = CameraModelFromName(model);
             if (!id) throw InputError("model '" + model + "': unknown camera model");
             if (static_cast<int>(params.size()) != NumCameraParams(*id)) {
               throw InputError("model " + model + " has " + std::to_string(NumCameraParams(*id)) +
                                " parameters, got " + std::to_string(params.size()));
             }
             Camera c(*id, width, height, std::move(params));
             std::string why;
             if (!c.IsValid(&why)) throw InputError("invalid camera: " + why);
             return c;
           }),
           py::arg("model"), py::arg("width"), py::arg("height"), py::arg("params"))
      .def_property_readonly("model", [](const Camera& c) { return std::string(CameraModelName(c.model())); })
      .def_property_readonly("width", &Camera::width)
      .def_property_readonly("height", &Camera::height)
      .def_property_readonly("params", [](const Camera& c) {
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(c.params().data(), c.NumParams()));
      })
      .def_property_readonly("param_names", [](const Camera& c) {
        std::vector<std::string> names;
        for (auto n : c.ParamNames()) names.emplace_back(n);
        return names;
      })
      .def_property_readonly("K", &Camera::K)
      .def("project",
           [](const Camera& c, const Points3& points_in_cam) {
             Points2 out(points_in_cam.rows(), 2);
             for (Eigen::Index i = 0; i < points_in_cam.rows(); ++i) {
               Eigen::Vector2d px;
               if (!c.Project(points_in_cam.row(i).transpose(), &px)) px.setConstant(std::nan(""));
               out.row(i) = px.transpose();
             }
             return out;
           },
           py::arg("points_in_cam"), "Pixels (N x 2) of points (N x 3) in the camera frame; NaN behind it")
      .def("to_dict", [](const Camera& c) { return ToPython(CameraToJson(c)); })
      .def_static("from_dict", [](const py::object& d) {
        const nlohmann::json j = FromPython(d, "camera");
        return CameraFromJson(JsonField(j, "camera"));
      })
      .def("to_text", [](const Camera& c, const std::string& format) {
             const auto f = CameraFormatFromName(format);
             if (!f) throw InputError("format '" + format + "': expected one of " + CameraFormatNames());
             return CameraToText(c, *f);
           }, py::arg("format"), "The camera file text in FORMAT (json, opencv-yaml, opencv-xml, ros, visp, kalibr)")
      .def_static("from_text", [](const std::string& text, const std::string& format) {
             const auto f = CameraFormatFromName(format);
             if (!f) throw InputError("format '" + format + "': expected one of " + CameraFormatNames());
             return CameraFromText(text, *f, "text");
           }, py::arg("text"), py::arg("format"))
      .def("__repr__", [](const Camera& c) { return "Camera(" + CameraToJson(c).dump() + ")"; });

  py::class_<Calibration>(m, "Calibration", "Result of calibrate(); to_dict() is RESULT.json")
      .def_property_readonly("status", [](const Calibration& c) { return std::string(StatusName(c.result.status)); })
      .def_property_readonly("camera", [](const Calibration& c) { return c.result.camera; })
      .def_property_readonly("stddev", [](const Calibration& c) {
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(c.result.stddev.data(), c.result.stddev.size()));
      })
      .def_property_readonly("covariance", [](const Calibration& c) { return c.result.covariance; })
      .def_property_readonly("cam_from_object", [](const Calibration& c) {
        std::vector<Eigen::Matrix4d> poses;
        for (const ViewCalibration& v : c.result.views) poses.push_back(v.cam_from_object.ToMatrix());
        return poses;
      })
      .def_property_readonly("rms_px", [](const Calibration& c) { return c.result.rms_px; })
      .def_property_readonly("max_px", [](const Calibration& c) { return c.result.max_px; })
      .def_property_readonly("sigma_px", [](const Calibration& c) { return c.result.sigma_px; })
      .def_property_readonly("c2", [](const Calibration& c) { return c.result.c2; })
      .def_property_readonly("dof", [](const Calibration& c) { return c.result.dof; })
      .def_property_readonly("iterations", [](const Calibration& c) { return c.result.iterations; })
      .def("to_dict", [](const Calibration& c) { return ToPython(c.Json()); })
      .def("__getitem__", [](const Calibration& c, const std::string& key) {
        const nlohmann::json& j = c.Json();
        if (!j.contains(key)) throw py::key_error(key);
        return ToPython(j[key]);
      });

  py::class_<Robot>(m, "Robot",
                    "A serial arm: presets, ROBOT.json or URDF; forward kinematics, Jacobian, closed-form "
                    "inverse kinematics of 6R arms (RR-0994 (2.1), docs/robot.md)")
      .def_static("preset", [](const std::string& name) {
             std::optional<RobotModel> r = RobotModel::Preset(name);
             if (!r) {
               std::string names;
               for (const std::string& n : RobotModel::PresetNames()) names += (names.empty() ? "" : ", ") + n;
               throw InputError("unknown robot preset '" + name + "' (presets: " + names + ")");
             }
             return Robot{std::move(*r), nullptr};
           }, py::arg("name"), "A preset arm: see Robot.presets()")
      .def_static("presets", &RobotModel::PresetNames)
      .def_static("load", [](const std::string& preset_or_path) { return Robot{ReadRobot(preset_or_path), nullptr}; },
                  py::arg("preset_or_path"), "A preset name or a ROBOT.json file")
      .def_static("from_dict", [](const py::object& d) {
             const nlohmann::json j = FromPython(d, "robot");
             return Robot{RobotFromJson(JsonField(j, "robot")), nullptr};
           }, py::arg("robot"), "A ROBOT.json dict")
      .def_static("from_urdf", [](const std::string& path, const std::string& base_link, const std::string& tip_link,
                                  double length_scale) {
             return RobotFromUrdf("", path, base_link, tip_link, length_scale, true);
           }, py::arg("path"), py::arg("base_link"), py::arg("tip_link"), py::arg("length_scale") = 1.0,
           "The chain base_link -> tip_link of a URDF file (lengths times length_scale: 1000 for mm)")
      .def_static("from_urdf_string", [](const std::string& xml, const std::string& base_link,
                                         const std::string& tip_link, double length_scale) {
             return RobotFromUrdf(xml, "urdf", base_link, tip_link, length_scale, false);
           }, py::arg("xml"), py::arg("base_link"), py::arg("tip_link"), py::arg("length_scale") = 1.0)
      .def_property_readonly("name", [](const Robot& r) { return r.model.name(); })
      .def_property_readonly("num_joints", [](const Robot& r) { return r.model.num_joints(); })
      .def_property_readonly("joint_names", [](const Robot& r) {
        std::vector<std::string> names;
        for (const Joint& j : r.model.joints()) names.push_back(j.name);
        return names;
      })
      .def_property_readonly("joint_types", [](const Robot& r) {
        std::vector<std::string> types;
        for (const Joint& j : r.model.joints()) types.push_back(j.type == JointType::kRevolute ? "revolute" : "prismatic");
        return types;
      })
      .def_property("zeros", [](const Robot& r) { return Eigen::VectorXd(r.model.Zeros()); },
                    [](Robot& r, const Eigen::VectorXd& q0) {
                      r.model.SetZeros(r.Readings(q0, "zeros"));
                      r.ik.reset();
                    },
                    "Joint zeros q0 (radians / length units): a reading q is the angle q - q0 from the rest pose")
      .def_property_readonly("last_from_wrist", [](const Robot& r) { return r.model.last_from_wrist().ToMatrix(); })
      .def("fk",
           [](const Robot& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& q) -> py::object {
             if (q.ndim() == 1) {
               const Eigen::Map<const Eigen::VectorXd> v(q.data(), q.shape(0));
               return py::cast(Eigen::Matrix4d(r.model.BaseFromWrist(r.Readings(v, "q")).ToMatrix()));
             }
             if (q.ndim() != 2) throw InputError("q: expected n joint values or an N x n array");
             std::vector<Eigen::Matrix4d> out;
             for (py::ssize_t i = 0; i < q.shape(0); ++i) {
               const Eigen::Map<const Eigen::VectorXd> v(q.data() + i * q.shape(1), q.shape(1));
               out.push_back(r.model.BaseFromWrist(r.Readings(v, "q")).ToMatrix());
             }
             return StackMatrices(out);
           },
           py::arg("q"), "base_from_wrist (4 x 4) at readings q (n; or N x 4 x 4 for N x n)")
      .def("frames",
           [](const Robot& r, const Eigen::VectorXd& q) {
             JointFrames f;
             r.model.Frames(r.Readings(q, "q"), &f);
             std::vector<Eigen::Matrix4d> out;
             for (const Rigid3& t : f) out.push_back(t.ToMatrix());
             return StackMatrices(out);
           },
           py::arg("q"), "base_from_joint_i for i = 0..n ((n+1) x 4 x 4; 0: the base)")
      .def("jacobian",
           [](const Robot& r, const Eigen::VectorXd& q) { return Eigen::MatrixXd(r.model.GeometricJacobian(r.Readings(q, "q"))); },
           py::arg("q"), "Geometric Jacobian (6 x n) of the wrist in the base frame: rows (v; omega)")
      .def("ik",
           [](const Robot& r, const Eigen::Matrix4d& base_from_wrist) {
             const InverseKinematics& ik = r.Ik();
             const Rigid3 target = RigidFromMatrix(base_from_wrist);
             IkResult res;
             {
               py::gil_scoped_release release;
               res = ik.Solve(target);
             }
             if (res.status == Status::kInvalidInput) throw InputError(OneLine(res.message));
             if (res.status != Status::kOk)
               throw UnreachableError(std::string(StatusName(res.status)) + ": " + OneLine(res.message));
             py::list out;
             for (int k = 0; k < res.num_solutions; ++k) {
               const IkSolution& s = res.solutions[k];
               py::dict d;
               d["q"] = Eigen::VectorXd(s.q);
               d["configuration"] = s.configuration.Label();
               d["shoulder_singular"] = s.shoulder_singular;
               d["elbow_singular"] = s.elbow_singular;
               d["wrist_singular"] = s.wrist_singular;
               out.append(d);
             }
             return out;
           },
           py::arg("base_from_wrist"),
           "Every closed-form solution (up to 8) of a 6R arm for a base_from_wrist 4 x 4: "
           "[{'q', 'configuration', 'shoulder_singular', 'elbow_singular', 'wrist_singular'}]")
      .def("to_dict", [](const Robot& r) { return ToPython(RobotToJson(r.model)); })
      .def("__repr__", [](const Robot& r) {
        return "Robot('" + r.model.name() + "', " + std::to_string(r.model.num_joints()) + " joints)";
      });

  m.def("read_camera", &ReadCameraFile, py::arg("path"),
        "A camera file of any supported format (CAMERA.json, RESULT.json, OpenCV, ROS, ViSP, Kalibr)");

  m.def("calibrate", &Calibrate, py::arg("views"), py::arg("width"), py::arg("height"),
        py::arg("model") = "rr0994", py::arg("fix") = std::map<std::string, std::optional<double>>{},
        py::arg("equal_focal") = false,
        "Calibrate from views [(object N x 3, image N x 2), ...]; returns a Calibration (attributes; "
        "to_dict() or [key]: the RESULT.json content). "
        "fix: {name: value} (None: at its initial value)");

  m.def("pose",
        [](const Camera& camera, const Points3& object, const Points2& image) {
          const std::vector<View> views = {MakeView(object, image, "view0")};
          const PoseOptions options;
          std::vector<PoseResult> poses = {EstimatePose(camera, views[0].points, options)};
          if (!poses[0].IsUsable()) {
            if (poses[0].status == Status::kInvalidInput) throw InputError(OneLine(poses[0].message));
            throw CalibrationError(std::string(StatusName(poses[0].status)) + ": " + OneLine(poses[0].message));
          }
          return ToPython(PoseResultToJson(views, poses, options));
        },
        py::arg("camera"), py::arg("object"), py::arg("image"),
        "cam_from_object of one view; returns the POSE.json dict");

  m.def("render",
        [](const Camera& camera, const Eigen::Matrix4d& cam_from_object, const py::object& target,
           int stage) {
          DiskGridTarget t;
          if (!target.is_none()) {
            const nlohmann::json j = FromPython(target, "target");
            t = TargetFromJson(JsonField(j, "target"));
          }
          if (stage < 0 || stage >= static_cast<int>(t.stage_z.size())) {
            throw InputError("stage " + std::to_string(stage) + ": the target has " +
                             std::to_string(t.stage_z.size()) + " stage positions");
          }
          const RenderResult r = RenderTarget(camera, RigidFromMatrix(cam_from_object), t, stage);
          if (!r.IsUsable()) throw InputError(OneLine(r.message));
          Points2 centres(r.disks.size(), 2);
          for (std::size_t i = 0; i < r.disks.size(); ++i) centres.row(i) = r.disks[i].centroid_px.transpose();
          return py::make_tuple(ImageToNumpy(r.image), centres);
        },
        py::arg("camera"), py::arg("cam_from_object"), py::arg("target") = py::none(),
        py::arg("stage") = 0,
        "Image (H x W uint16) of the disk target (TARGET.json dict, default the report's) and the "
        "true area centroids (rows*cols x 2)");

  m.def("detect",
        [](py::array_t<uint16_t, py::array::c_style | py::array::forcecast> image, int rows, int cols,
           int max_value) {
          if (image.ndim() != 2) throw InputError("image: expected a 2-D (H x W) array");
          if (max_value < 1 || max_value > 65535) throw InputError("max_value: expected 1..65535");
          GrayImage g(static_cast<int>(image.shape(1)), static_cast<int>(image.shape(0)), max_value);
          std::copy(image.data(), image.data() + image.size(), g.pixels.begin());
          DiskGridDetection d;
          {
            py::gil_scoped_release release;
            d = DetectDiskGrid(g, rows, cols);
          }
          if (!d.IsUsable()) throw CalibrationError(std::string(StatusName(d.status)) + ": " + OneLine(d.message));
          Points2 pts(d.grid.size(), 2);
          for (std::size_t i = 0; i < d.grid.size(); ++i) {
            const Eigen::Vector2d p = d.grid[i].found ? d.grid[i].image : Eigen::Vector2d::Constant(std::nan(""));
            pts.row(i) = p.transpose();
          }
          py::dict out;
          out["image_points"] = pts;
          out["num_found"] = d.num_found;
          out["threshold"] = d.threshold;
          return out;
        },
        py::arg("image"), py::arg("rows"), py::arg("cols"), py::arg("max_value") = 255,
        "Disk-grid centroids (rows*cols x 2, row-major, NaN where not found)");

  m.def("handeye",
        [](const py::object& data, const std::string& method, const std::string& mount,
           const std::string& robot_rotation_model) {
          const nlohmann::json j = FromPython(data, "data");
          HandEyeData d = HandEyeDataFromJson(JsonField(j, "data"));
          EstimateMissingCamFromObject(&d);
          HandEyeOptions options;
          const auto me = HandEyeMethodFromName(method);
          if (!me) throw InputError("method '" + method + "': unknown hand-eye method");
          options.method = *me;
          const auto mo = HandEyeMountFromName(mount);
          if (!mo) throw InputError("mount '" + mount + "': expected 'eye-in-hand' or 'eye-to-hand'");
          options.mount = *mo;
          const auto rm = HandEyeRobotRotationModelFromName(robot_rotation_model);
          if (!rm)
            throw InputError("robot_rotation_model '" + robot_rotation_model +
                             "': expected 'select', 'isotropic', 'vertical' or 'per-axis'");
          options.robot_rotation_model = *rm;
          const HandEyeResult r = CalibrateHandEye(d.poses, options, d.camera ? &*d.camera : nullptr);
          if (!r.IsUsable()) {
            if (r.status == Status::kInvalidInput) throw InputError(OneLine(r.message));
            throw CalibrationError(std::string(StatusName(r.status)) + ": " + OneLine(r.message));
          }
          return ToPython(HandEyeResultToJson(r));
        },
        py::arg("data"), py::arg("method") = "refine", py::arg("mount") = "eye-in-hand",
        py::arg("robot_rotation_model") = "select",
        "Hand-eye calibration of a DATA.json dict (as `eyeinhand handeye --mount M --robot-rotation-model R`); "
        "returns the X.json dict");

  m.def("validate",
        [](const py::object& data, const Eigen::Matrix4d& wrist_from_cam) {
          const nlohmann::json j = FromPython(data, "data");
          HandEyeData d = HandEyeDataFromJson(JsonField(j, "data"));
          EstimateMissingCamFromObject(&d);
          const ChainValidation v = ValidateChain(d.poses, RigidFromMatrix(wrist_from_cam),
                                                  d.camera ? &*d.camera : nullptr);
          return ToPython(ChainValidationToJson(v));
        },
        py::arg("data"), py::arg("wrist_from_cam"), "Chain validation (RR-0994 ch. 5) of a DATA.json dict");

  // For bench/python_calibrate_bench.py: process CPU seconds per CalibrateCamera call timed inside
  // C++ on the same views (the clock of Python's time.process_time), so the Python call can be
  // compared with the library call alone.
  m.def("_calibrate_seconds_in_cpp",
        [](const std::vector<std::pair<Points3, Points2>>& views, int width, int height,
           const std::string& model, int repeats) {
          const CalibrationOptions options = MakeCalibrationOptions(model, {}, false);
          const std::vector<View> v = MakeViews(views);
          py::gil_scoped_release release;
          const auto cpu = [] {
            timespec ts{};
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
            return ts.tv_sec + 1e-9 * ts.tv_nsec;
          };
          const double start = cpu();
          for (int i = 0; i < repeats; ++i) RunCalibration(v, width, height, options);
          return (cpu() - start) / repeats;
        });
}
