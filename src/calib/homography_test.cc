#include "eyeinhand/calib/homography.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "eyeinhand/util/error.h"
#include "linear_test_scenes.h"

namespace eyeinhand {
namespace {

using testing::RelativeError;
using testing::Scene;

constexpr double kExact = 1e-9;

// Plane coordinates (object z = 0) and pixels of a scene.
void Split(const Scene& scene, std::vector<Eigen::Vector2d>* plane, std::vector<Eigen::Vector2d>* pixels) {
  plane->clear();
  pixels->clear();
  for (const auto& p : scene.points) {
    plane->push_back(p.object.head<2>());
    pixels->push_back(p.image);
  }
}

// H = K [r1 r2 t] normalised like the estimate (unit norm, same sign).
Eigen::Matrix3d TrueHomography(const Scene& scene) {
  Eigen::Matrix3d m;
  m.col(0) = scene.cam_from_object.rotation.col(0);
  m.col(1) = scene.cam_from_object.rotation.col(1);
  m.col(2) = scene.cam_from_object.translation;
  const Eigen::Matrix3d h = scene.camera.K() * m;
  return h / h.norm();
}

double ImageCost(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& plane,
                 const std::vector<Eigen::Vector2d>& pixels) {
  double c = 0.0;
  for (size_t i = 0; i < plane.size(); ++i)
    c += ((H * plane[i].homogeneous()).hnormalized() - pixels[i]).squaredNorm();
  return c;
}

TEST(EstimateHomography, ExactOnRandomPlanarScenes) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 300; ++trial) {
    const Camera camera = testing::RandomPinholeCamera(rng);
    const Scene scene = testing::RandomPlanarScene(rng, camera, std::vector<int>{4, 5, 12, 48}[trial % 4],
                                                   70.0, 0.0);
    std::vector<Eigen::Vector2d> plane, pixels;
    Split(scene, &plane, &pixels);
    const HomographyResult r = EstimateHomography(plane, pixels);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    EXPECT_LE((r.image_from_plane - TrueHomography(scene)).norm(), kExact) << "trial " << trial;
  }
}

TEST(EstimateHomography, RefinesTheImageErrorUnderNoise) {
  // Gauss-Newton must end at a minimum of the image error: no small perturbation of H lowers it.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Camera camera = testing::RandomPinholeCamera(rng);
    Scene scene = testing::RandomPlanarScene(rng, camera, 30);
    for (auto& p : scene.points) p.image += Eigen::Vector2d(noise(rng), noise(rng));
    std::vector<Eigen::Vector2d> plane, pixels;
    Split(scene, &plane, &pixels);
    const HomographyResult r = EstimateHomography(plane, pixels);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const double c0 = ImageCost(r.image_from_plane, plane, pixels);
    EXPECT_GT(c0, 0.0);
    EXPECT_LT(c0, 30 * 2.0);  // uniform +-1 px: E|e|^2 = 2/3 per point, minus fitted dof
    for (int k = 0; k < 9; ++k) {
      for (double sign : {-1.0, 1.0}) {
        Eigen::Matrix3d h = r.image_from_plane;
        h(k / 3, k % 3) += sign * 1e-6 * std::max(std::abs(h(k / 3, k % 3)), 1e-3 * h.norm());
        EXPECT_GE(ImageCost(h, plane, pixels), c0 * (1 - 1e-12)) << "entry " << k;
      }
    }
  }
}

TEST(EstimateHomography, BadInputs) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<Eigen::Vector2d> image = {{10, 10}, {50, 12}, {48, 60}, {9, 55}};
  EXPECT_TRUE(EstimateHomography(square, image).IsUsable());
  {  // fewer than 4 points
    const HomographyResult r = EstimateHomography(std::span(square).first(3), std::span(image).first(3));
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_NE(r.message.find("at least 4 points, got 3"), std::string::npos) << r.message;
  }
  {  // NaN
    auto bad = image;
    bad[2].y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(EstimateHomography(square, bad).status, Status::kInvalidInput);
  }
  {  // 3 of 4 collinear in the plane, or in the image
    const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {2, 0}, {0, 1}};
    const HomographyResult r = EstimateHomography(three, image);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;
    const std::vector<Eigen::Vector2d> flat = {{10, 10}, {50, 10}, {90, 10}, {9, 55}};
    EXPECT_EQ(EstimateHomography(square, flat).status, Status::kDegenerate);
  }
  {  // all collinear (many points)
    std::vector<Eigen::Vector2d> line, pix;
    for (int i = 0; i < 10; ++i) line.push_back({1.0 * i, 2.0 * i}), pix.push_back({3.0 * i, 1.0 + i});
    EXPECT_EQ(EstimateHomography(line, pix).status, Status::kDegenerate);
  }
  // Mismatched sizes are a caller bug.
  EXPECT_THROW(EstimateHomography(square, std::span(image).first(3)), InvalidArgument);
}

TEST(PlaneFrame, CentroidNormalAndPrincipalDirection) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3 object_from_board(testing::RandomRotation(rng),
                                   Eigen::Vector3d(testing::Uniform(rng, -500, 500), 20, 30));
    std::vector<PointObservation> pts;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 12; ++j) {  // elongated along the board's x
        pts.push_back({object_from_board * Eigen::Vector3d(10.0 * j, 10.0 * i, 0.0), {}});
        centroid += pts.back().object / 36.0;
      }
    const Rigid3 object_from_plane = PlaneFrame(pts);
    EXPECT_TRUE(IsRigid(object_from_plane.rotation, 1e-12));
    EXPECT_LE((object_from_plane.translation - centroid).norm(), 1e-9);
    const Rigid3 plane_from_object = object_from_plane.Inverse();
    for (const auto& p : pts) EXPECT_LE(std::abs((plane_from_object * p.object).z()), 1e-10);
    EXPECT_NEAR(std::abs(object_from_plane.rotation.col(2).dot(object_from_board.rotation.col(2))), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(object_from_plane.rotation.col(0).dot(object_from_board.rotation.col(0))), 1.0, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// InitializeFromPlanarViews

std::vector<View> MakeViews(const std::vector<Scene>& scenes) {
  std::vector<View> views;
  for (size_t k = 0; k < scenes.size(); ++k) views.push_back({"v" + std::to_string(k), scenes[k].points});
  return views;
}

void ExpectExact(const PlanarInitResult& r, const Camera& truth, const std::vector<Scene>& scenes) {
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_EQ(r.camera.model(), truth.model());
  EXPECT_EQ(r.camera.width(), truth.width());
  EXPECT_EQ(r.camera.height(), truth.height());
  EXPECT_TRUE(r.camera.HasNoDistortion());
  for (int k = 0; k < 4; ++k)
    EXPECT_LE(RelativeError(r.camera.params()[k], truth.params()[k]), kExact)
        << r.camera.ParamNames()[k] << ": " << r.camera.params()[k] << " vs " << truth.params()[k];
  ASSERT_EQ(r.cam_from_object.size(), scenes.size());
  for (size_t v = 0; v < scenes.size(); ++v) {
    EXPECT_LE(RotationDistance(r.cam_from_object[v], scenes[v].cam_from_object), kExact);
    EXPECT_LE(TranslationDistance(r.cam_from_object[v], scenes[v].cam_from_object) /
                  scenes[v].cam_from_object.translation.norm(),
              kExact);
  }
}

TEST(InitializeFromPlanarViews, ExactWithThreeOrMoreTiltedViews) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 100; ++trial) {
    const CameraModelId model = trial % 2 ? CameraModelId::kOpenCv : CameraModelId::kRr0994;
    const Camera camera = testing::RandomPinholeCamera(rng, model);
    std::vector<Scene> scenes;
    const int num_views = 3 + trial % 5;
    for (int v = 0; v < num_views; ++v) scenes.push_back(testing::RandomPlanarScene(rng, camera, 48));
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectExact(InitializeFromPlanarViews(MakeViews(scenes), model, camera.width(), camera.height()),
                camera, scenes);
  }
}

TEST(InitializeFromPlanarViews, ExactWithTwoViews) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const Camera camera = testing::RandomPinholeCamera(rng);
    const std::vector<Scene> scenes = {testing::RandomPlanarScene(rng, camera, 30),
                                       testing::RandomPlanarScene(rng, camera, 30)};
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectExact(InitializeFromPlanarViews(MakeViews(scenes), CameraModelId::kRr0994, camera.width(),
                                          camera.height()),
                camera, scenes);
  }
}

TEST(InitializeFromPlanarViews, EqualFocalLengths) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 100; ++trial) {
    Camera camera = testing::RandomPinholeCamera(rng);
    camera.mutable_params()[1] = camera.params()[0];
    std::vector<Scene> scenes;
    for (int v = 0; v < 2 + trial % 3; ++v) scenes.push_back(testing::RandomPlanarScene(rng, camera, 30));
    SCOPED_TRACE("trial " + std::to_string(trial));
    const PlanarInitResult r = InitializeFromPlanarViews(MakeViews(scenes), CameraModelId::kRr0994,
                                                         camera.width(), camera.height(), true);
    ExpectExact(r, camera, scenes);
    EXPECT_EQ(r.camera.fx(), r.camera.fy());
  }
  // On a camera with fx != fy (data inconsistent with the constraint) fx = fy is still returned.
  const Camera camera = Camera::Rr0994(400, 500, 121, 141, 0, 256, 256);
  std::vector<Scene> scenes;
  for (int v = 0; v < 3; ++v) scenes.push_back(testing::RandomPlanarScene(rng, camera, 30));
  const PlanarInitResult r = InitializeFromPlanarViews(MakeViews(scenes), CameraModelId::kRr0994, 256,
                                                       256, true);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_EQ(r.camera.fx(), r.camera.fy());
  EXPECT_TRUE(r.camera.IsValid());
}

TEST(InitializeFromPlanarViews, ExactWithOneViewWhenPrincipalPointIsCentredAndFocalsEqual) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    Camera camera = testing::RandomPinholeCamera(rng);
    camera.mutable_params()[1] = camera.params()[0];
    camera.mutable_params()[2] = 0.5 * (camera.width() - 1);
    camera.mutable_params()[3] = 0.5 * (camera.height() - 1);
    const std::vector<Scene> scenes = {testing::RandomPlanarScene(rng, camera, 20)};
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectExact(InitializeFromPlanarViews(MakeViews(scenes), CameraModelId::kRr0994, camera.width(),
                                          camera.height()),
                camera, scenes);
  }
}

TEST(InitializeFromPlanarViews, BadInputs) {
  std::mt19937 rng(8);
  const Camera camera = testing::RandomPinholeCamera(rng);
  std::vector<Scene> scenes;
  for (int v = 0; v < 3; ++v) scenes.push_back(testing::RandomPlanarScene(rng, camera, 20));
  const int w = camera.width(), h = camera.height();
  const CameraModelId model = CameraModelId::kRr0994;
  ASSERT_TRUE(InitializeFromPlanarViews(MakeViews(scenes), model, w, h).IsUsable());
  {  // no views
    EXPECT_EQ(InitializeFromPlanarViews({}, model, w, h).status, Status::kInvalidInput);
  }
  {  // a view that is not planar
    auto views = MakeViews(scenes);
    views[1] = {"cube", testing::RandomScene3D(rng, camera, 20).points};
    const PlanarInitResult r = InitializeFromPlanarViews(views, model, w, h);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("'cube' is not planar"), std::string::npos) << r.message;
  }
  {  // a view with fewer than 4 points
    auto views = MakeViews(scenes);
    views[2].points.resize(3);
    const PlanarInitResult r = InitializeFromPlanarViews(views, model, w, h);
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_NE(r.message.find("needs at least 4 points, got 3"), std::string::npos) << r.message;
  }
  {  // NaN
    auto views = MakeViews(scenes);
    views[0].points[5].image.x() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(InitializeFromPlanarViews(views, model, w, h).status, Status::kInvalidInput);
  }
  {  // collinear view
    auto views = MakeViews(scenes);
    for (size_t i = 0; i < views[0].points.size(); ++i) {
      views[0].points[i].object = Eigen::Vector3d(10.0 * i, 5.0 * i, 0);
    }
    EXPECT_EQ(InitializeFromPlanarViews(views, model, w, h).status, Status::kDegenerate);
  }
  {  // the same view twice: the intrinsics are not determined
    const PlanarInitResult r =
        InitializeFromPlanarViews(MakeViews({scenes[0], scenes[0]}), model, w, h);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("tilt the board"), std::string::npos) << r.message;
  }
  {  // one fronto-parallel view: the focal length is not determined
    Camera centred = camera;
    centred.mutable_params()[2] = 0.5 * (w - 1);
    centred.mutable_params()[3] = 0.5 * (h - 1);
    Scene s = testing::RandomPlanarScene(rng, centred, 20, 0.0, 0.0);
    const PlanarInitResult r = InitializeFromPlanarViews(MakeViews({s}), model, w, h);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("tilt the board"), std::string::npos) << r.message;
  }
  {  // bad image size
    EXPECT_EQ(InitializeFromPlanarViews(MakeViews(scenes), model, 0, h).status, Status::kInvalidInput);
  }
}

}  // namespace
}  // namespace eyeinhand
