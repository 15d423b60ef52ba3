// A camera calibrated by eyeinhand and written as OpenCV FileStorage YAML/XML loads in
// cv::FileStorage and cv::projectPoints reproduces eyeinhand's projection of every calibration
// point; and a camera written by cv::FileStorage reads back digit for digit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/io/camera_formats.h"
#include "support/datasets.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;

TEST(OpenCvCameraFile, CalibratedCameraProjectsLikeOursInOpenCv) {
  const fs::path calib1 = fs::path(EYEINHAND_SHARED_DATA_DIR) / "opencv_extra_calib1" / "calib1.dat";
  if (!fs::exists(calib1)) GTEST_SKIP() << "shared data not present";
  const OpenCvCalib1Dataset d = ReadOpenCvCalib1(calib1);
  CalibrationOptions options;
  options.model = CameraModelId::kOpenCv;
  const CalibrationResult r = CalibrateCamera(d.views, d.width, d.height, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  const fs::path dir = fs::temp_directory_path() / "eyeinhand_opencv_camera_file_test";
  fs::create_directories(dir);
  for (CameraFormat format : {CameraFormat::kOpenCvYaml, CameraFormat::kOpenCvXml}) {
    SCOPED_TRACE(std::string(CameraFormatName(format)));
    const fs::path file = dir / (format == CameraFormat::kOpenCvYaml ? "cam.yml" : "cam.xml");
    std::ofstream(file) << CameraToText(r.camera, format);
    cv::FileStorage fs(file.string(), cv::FileStorage::READ);
    ASSERT_TRUE(fs.isOpened());
    cv::Mat K, D;
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    EXPECT_EQ(static_cast<int>(fs["image_width"]), r.camera.width());
    EXPECT_EQ(static_cast<int>(fs["image_height"]), r.camera.height());
    ASSERT_EQ(K.type(), CV_64F);
    ASSERT_EQ(D.total(), 5u);
    double worst = 0.0;
    int n = 0;
    for (std::size_t v = 0; v < d.views.size(); ++v) {
      const Rigid3& pose = r.views[v].cam_from_object;
      const Eigen::Vector3d rv = pose.RotationVector();
      const cv::Vec3d rvec(rv.x(), rv.y(), rv.z());
      const cv::Vec3d tvec(pose.translation.x(), pose.translation.y(), pose.translation.z());
      std::vector<cv::Point3d> object;
      for (const PointObservation& p : d.views[v].points) object.emplace_back(p.object.x(), p.object.y(), p.object.z());
      std::vector<cv::Point2d> projected;
      cv::projectPoints(object, rvec, tvec, K, D, projected);
      for (std::size_t i = 0; i < object.size(); ++i) {
        // OpenCV rebuilds R from the rotation vector (Rodrigues): compare with ours from the same.
        const Rigid3 same = Rigid3::FromRotationVector(rv, pose.translation);
        Eigen::Vector2d ours;
        ASSERT_TRUE(r.camera.Project(same * d.views[v].points[i].object, &ours));
        worst = std::max(worst, std::hypot(projected[i].x - ours.x(), projected[i].y - ours.y()));
        ++n;
      }
    }
    EXPECT_EQ(n, 7 * 35);
    EXPECT_LT(worst, 1e-9) << "max |OpenCV - eyeinhand| over " << n << " points";
    RecordProperty(std::string(CameraFormatName(format)) + "_max_px", std::to_string(worst));
    std::cout << CameraFormatName(format) << ": " << n << " points, max |OpenCV - eyeinhand| = "
              << worst << " px\n";
  }
  fs::remove_all(dir);
}

// The opencv-rational (with thin prism) and fisheye models written as OpenCV YAML: OpenCV's own
// projection (cv::projectPoints with 12 coefficients, cv::fisheye::projectPoints) of points up to
// 60 degrees off the axis agrees with ours to 1e-9 px, so the models are OpenCV's.
TEST(OpenCvCameraFile, RationalThinPrismAndFisheyeProjectLikeOpenCv) {
  const fs::path dir = fs::temp_directory_path() / "eyeinhand_opencv_camera_file_test3";
  fs::create_directories(dir);
  const std::vector<Camera> cameras = {
      Camera(CameraModelId::kRational, 1280, 960,
             {640, 641, 642, 478, 0.62, 0.11, 8e-4, -6e-4, 0.004, 0.95, 0.25, 0.02, 2e-3, -4e-4, -1.5e-3, 3e-4, 0}),
      Camera(CameraModelId::kFisheye, 1280, 960, {330, 331, 642, 478, 0.03, -0.01, 0.004, -0.001})};
  for (const Camera& cam : cameras) {
    SCOPED_TRACE(std::string(CameraModelName(cam.model())));
    const fs::path file = dir / "cam.yml";
    std::ofstream(file) << CameraToText(cam, CameraFormat::kOpenCvYaml);
    cv::FileStorage fs(file.string(), cv::FileStorage::READ);
    ASSERT_TRUE(fs.isOpened());
    cv::Mat K, D;
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    const bool fisheye = cam.model() == CameraModelId::kFisheye;
    ASSERT_EQ(D.total(), fisheye ? 4u : 12u);
    EXPECT_EQ(static_cast<int>(fs["fisheye_model"]), fisheye ? 1 : 0);
    std::vector<cv::Point3d> object;
    for (int i = -6; i <= 6; ++i)
      for (int j = -6; j <= 6; ++j) {
        const double t = std::tan(60.0 * M_PI / 180.0) / 6.0;  // |x/z| up to tan(60 deg) per axis
        if (std::hypot(i * t, j * t) <= std::tan(60.0 * M_PI / 180.0)) object.emplace_back(i * t, j * t, 1.0);
      }
    std::vector<cv::Point2d> projected;
    const cv::Vec3d zero(0, 0, 0);
    if (fisheye) {
      cv::fisheye::projectPoints(object, projected, zero, zero, K, D);
    } else {
      cv::projectPoints(object, zero, zero, K, D, projected);
    }
    double worst = 0.0;
    for (std::size_t i = 0; i < object.size(); ++i) {
      Eigen::Vector2d ours;
      ASSERT_TRUE(cam.Project({object[i].x, object[i].y, object[i].z}, &ours));
      worst = std::max(worst, (ours - Eigen::Vector2d(projected[i].x, projected[i].y)).norm());
    }
    EXPECT_LT(worst, 1e-9) << "max |OpenCV - eyeinhand| over " << object.size() << " points";
  }
  fs::remove_all(dir);
}

TEST(OpenCvCameraFile, FileWrittenByOpenCvReadsBackExactly) {
  const fs::path dir = fs::temp_directory_path() / "eyeinhand_opencv_camera_file_test2";
  fs::create_directories(dir);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 812.3456789012345, 0, 321.123456789, 0, 809.87654321,
                     243.987654321, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.2712345, 0.0912345, 1.2345e-3, -6.789e-4, -0.0123456789);
  for (const char* name : {"cv.yml", "cv.xml"}) {
    const std::string file = (dir / name).string();
    {
      cv::FileStorage fs(file, cv::FileStorage::WRITE);
      fs << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << K
         << "distortion_coefficients" << D << "avg_reprojection_error" << 0.25;
    }
    const Camera c = ReadCameraFile(file);
    EXPECT_EQ(c.params(), (std::vector<double>{812.3456789012345, 809.87654321, 321.123456789,
                                               243.987654321, -0.2712345, 0.0912345, 1.2345e-3,
                                               -6.789e-4, -0.0123456789, 0.0}))
        << name;
    EXPECT_EQ(c.width(), 640);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand
