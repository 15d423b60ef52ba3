#include "eyeinhand/io/camera_formats.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

const std::filesystem::path kShared = EYEINHAND_SHARED_DATA_DIR;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Camera FullOpenCv() {
  return Camera::OpenCv({.fx = 812.3456789012345, .fy = 809.87654321, .cx = 321.123456789,
                         .cy = 243.987654321, .k1 = -0.2712345, .k2 = 0.0912345, .p1 = 1.2345e-3,
                         .p2 = -6.789e-4, .k3 = -0.0123456789, .width = 640, .height = 480});
}

// Largest pixel difference between two cameras over a grid of normalised points in the image.
double MaxProjectionDifference(const Camera& a, const Camera& b) {
  double worst = 0.0;
  for (double x = -0.4; x <= 0.4; x += 0.05) {
    for (double y = -0.3; y <= 0.3; y += 0.05) {
      worst = std::max(worst, (a.ImageFromNormalized({x, y}) - b.ImageFromNormalized({x, y})).norm());
    }
  }
  return worst;
}

void ExpectSameCamera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.model(), b.model());
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  EXPECT_EQ(a.params(), b.params());  // exact: every writer prints 17 significant digits
}

TEST(CameraFormats, EveryFormatRoundTripsExactlyAndIsDetected) {
  const Camera full = FullOpenCv();
  Camera radtan = full;
  radtan.mutable_params()[8] = 0.0;  // Kalibr's radtan: no k3
  Camera k1_only = Camera::OpenCv({.fx = 607.5, .fy = 607.25, .cx = 323.5, .cy = 243.25,
                                   .k1 = -0.25, .width = 640, .height = 480});
  const std::vector<std::pair<CameraFormat, Camera>> cases = {
      {CameraFormat::kJson, full},       {CameraFormat::kOpenCvYaml, full},
      {CameraFormat::kOpenCvXml, full},  {CameraFormat::kRosYaml, full},
      {CameraFormat::kKalibrYaml, radtan}, {CameraFormat::kVispXml, k1_only}};
  for (const auto& [format, camera] : cases) {
    SCOPED_TRACE(std::string(CameraFormatName(format)));
    const std::string text = CameraToText(camera, format);
    ASSERT_EQ(DetectCameraFormat(text), format) << text;
    ExpectSameCamera(CameraFromText(text, format, "x"), camera);
  }
}

Camera Rational(bool thin_prism) {
  const double s = thin_prism ? 1.0 : 0.0;
  return Camera(CameraModelId::kRational, 640, 480,
                {812.25, 809.5, 321.125, 243.75, 0.41, -0.052, 1.25e-3, -6.5e-4, 0.0031, 0.73, 0.061,
                 -0.0042, s * 1.5e-3, s * -2.5e-4, s * 7.5e-4, s * 1.25e-4, 0.0});
}
Camera Fisheye() {
  return Camera(CameraModelId::kFisheye, 1280, 960, {231.125, 230.875, 641.5, 478.25, 0.031, -0.0112, 0.0043, -8.5e-4});
}

// The wide-angle and rational models in every format that holds them, exactly.
TEST(CameraFormats, EveryModelRoundTripsInTheFormatsThatHoldIt) {
  const Camera ds(CameraModelId::kDoubleSphere, 1280, 960, {180.5, 181.25, 642.125, 478.5, -0.21875, 0.59375});
  const Camera eucm(CameraModelId::kEucm, 1280, 960, {230.5, 231.25, 642.125, 478.5, 0.6125, 1.0525});
  const std::vector<std::pair<CameraFormat, Camera>> cases = {
      {CameraFormat::kOpenCvYaml, Rational(false)}, {CameraFormat::kOpenCvXml, Rational(false)},
      {CameraFormat::kRosYaml, Rational(false)},    {CameraFormat::kOpenCvYaml, Rational(true)},
      {CameraFormat::kOpenCvXml, Rational(true)},   {CameraFormat::kOpenCvYaml, Fisheye()},
      {CameraFormat::kOpenCvXml, Fisheye()},        {CameraFormat::kRosYaml, Fisheye()},
      {CameraFormat::kKalibrYaml, Fisheye()},       {CameraFormat::kKalibrYaml, ds},
      {CameraFormat::kKalibrYaml, eucm},            {CameraFormat::kJson, ds}};
  for (const auto& [format, camera] : cases) {
    SCOPED_TRACE(std::string(CameraFormatName(format)) + " " + std::string(CameraModelName(camera.model())));
    const std::string text = CameraToText(camera, format);
    ASSERT_EQ(DetectCameraFormat(text), format) << text;
    ExpectSameCamera(CameraFromText(text, format, "x"), camera);
  }
  EXPECT_NE(CameraToText(Fisheye(), CameraFormat::kRosYaml).find("distortion_model: equidistant"),
            std::string::npos);
  EXPECT_NE(CameraToText(Rational(false), CameraFormat::kRosYaml).find("distortion_model: rational_polynomial"),
            std::string::npos);
  EXPECT_NE(CameraToText(ds, CameraFormat::kKalibrYaml).find("intrinsics: [-0.21875, 0.59375, 180.5"),
            std::string::npos);
  // A rational file with k4..k6 = 0 is the opencv model.
  Camera plain = Rational(false);
  for (const char* k : {"k4", "k5", "k6"}) plain.mutable_params()[plain.ParamIndex(k)] = 0.0;
  const Camera back = CameraFromText(CameraToText(plain, CameraFormat::kRosYaml), CameraFormat::kRosYaml, "x");
  EXPECT_EQ(back.model(), CameraModelId::kOpenCv);
  EXPECT_LT(MaxProjectionDifference(plain, back), 1e-12);
}

// Each format refuses the models and terms it has no place for, naming them.
TEST(CameraFormats, ModelsAFormatCannotHoldAreRefused) {
  const Camera ds(CameraModelId::kDoubleSphere, 640, 480, {300, 300, 320, 240, -0.2, 0.6});
  const auto error = [](const Camera& c, CameraFormat f) { return ErrorOf([&] { CameraToText(c, f, "c"); }); };
  for (CameraFormat f : {CameraFormat::kOpenCvYaml, CameraFormat::kOpenCvXml, CameraFormat::kRosYaml,
                         CameraFormat::kVispXml})
    EXPECT_NE(error(ds, f).find("cannot hold this camera: model double-sphere has no equivalent"),
              std::string::npos) << CameraFormatName(f);
  for (CameraFormat f : {CameraFormat::kVispXml, CameraFormat::kKalibrYaml})
    EXPECT_NE(error(Rational(false), f).find("model opencv-rational has no equivalent"), std::string::npos)
        << CameraFormatName(f);
  EXPECT_NE(error(Fisheye(), CameraFormat::kVispXml).find("model fisheye has no equivalent"), std::string::npos);
  EXPECT_NE(error(Rational(true), CameraFormat::kRosYaml).find("thin prism s1..s4"), std::string::npos);
  Camera skewed = FullOpenCv();
  skewed.mutable_params()[skewed.ParamIndex("skew")] = 0.25;
  Camera rational_skewed = Rational(false);
  rational_skewed.mutable_params()[rational_skewed.ParamIndex("skew")] = 0.25;
  for (CameraFormat f : {CameraFormat::kOpenCvYaml, CameraFormat::kOpenCvXml, CameraFormat::kRosYaml,
                         CameraFormat::kVispXml, CameraFormat::kKalibrYaml}) {
    EXPECT_NE(error(skewed, f).find("skew = 0.25"), std::string::npos) << CameraFormatName(f);
    EXPECT_NE(error(rational_skewed, f).find("skew = 0.25"), std::string::npos) << CameraFormatName(f);
  }
}

TEST(CameraFormats, NoDistortionRoundTrips) {
  const Camera pinhole = Camera::OpenCv({.fx = 500, .fy = 501, .cx = 320, .cy = 240, .width = 640,
                                         .height = 480});
  for (CameraFormat f : {CameraFormat::kOpenCvYaml, CameraFormat::kOpenCvXml, CameraFormat::kRosYaml,
                         CameraFormat::kKalibrYaml, CameraFormat::kVispXml}) {
    const std::string text = CameraToText(pinhole, f);
    ExpectSameCamera(CameraFromText(text, f, "x"), pinhole);
  }
  EXPECT_NE(CameraToText(pinhole, CameraFormat::kVispXml).find("perspectiveProjWithoutDistortion"),
            std::string::npos);
  EXPECT_NE(CameraToText(pinhole, CameraFormat::kKalibrYaml).find("distortion_model: none"),
            std::string::npos);
}

TEST(CameraFormats, ACameraTheFormatCannotHoldIsRefused) {
  const Camera full = FullOpenCv();
  const std::string kalibr = ErrorOf([&] { CameraToText(full, CameraFormat::kKalibrYaml, "c.yaml"); });
  EXPECT_NE(kalibr.find("c.yaml: kalibr cannot hold this camera: k3 = "), std::string::npos) << kalibr;
  const std::string visp = ErrorOf([&] { CameraToText(full, CameraFormat::kVispXml, "c.xml"); });
  EXPECT_NE(visp.find("c.xml: visp cannot hold this camera: k2 = "), std::string::npos) << visp;
  const Camera rr = Camera::Rr0994(800, 805, 320, 240, -1e-7, 640, 480);
  for (CameraFormat f : {CameraFormat::kOpenCvYaml, CameraFormat::kRosYaml, CameraFormat::kVispXml}) {
    const std::string e = ErrorOf([&] { CameraToText(rr, f); });
    EXPECT_NE(e.find("model rr0994 with kd = "), std::string::npos) << e;
    EXPECT_NE(e.find("fx != fy"), std::string::npos) << e;
  }
  // JSON holds every model.
  ExpectSameCamera(CameraFromText(CameraToText(rr, CameraFormat::kJson), CameraFormat::kJson, "x"), rr);
}

TEST(CameraFormats, Rr0994WithEqualFocalsIsOpenCvK1Exactly) {
  // RR-0994 eq. (3.4) with Fx = Fy = f: a^2 + b^2 = f^2 r^2, so kd s = (kd f^2) r^2.
  const Camera rr = Camera::Rr0994(800, 800, 320, 240, -3.1e-7, 640, 480);
  for (CameraFormat f : {CameraFormat::kOpenCvYaml, CameraFormat::kRosYaml, CameraFormat::kVispXml,
                         CameraFormat::kKalibrYaml}) {
    const Camera back = CameraFromText(CameraToText(rr, f), f, "x");
    EXPECT_EQ(back.model(), CameraModelId::kOpenCv);
    EXPECT_DOUBLE_EQ(back.Param("k1"), -3.1e-7 * 800 * 800);
    EXPECT_LT(MaxProjectionDifference(rr, back), 1e-9);
  }
  const Camera rr_no_kd = Camera::Rr0994(800, 805, 320, 240, 0.0, 640, 480);
  EXPECT_LT(MaxProjectionDifference(
                rr_no_kd, CameraFromText(CameraToText(rr_no_kd, CameraFormat::kRosYaml),
                                         CameraFormat::kRosYaml, "x")),
            1e-12);
}

TEST(CameraFormats, OpenCvSampleReferenceFile) {
  const auto path = kShared / "opencv_samples_left_reference" / "left_intrinsics.yml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not present";
  const Camera c = ReadCameraFile(path.string());
  EXPECT_EQ(c.width(), 640);
  EXPECT_EQ(c.height(), 480);
  // INDEX.md section 8.
  const std::vector<double> expected = {535.91573396163199,     535.91573396163199,
                                        342.28315473308373,     235.57082909788173,
                                        -0.26637260909660682,   -0.038588898922304653,
                                        1.7831947042852964e-3,  -2.8122100441115472e-4,
                                        0.23839153080878486, 0.0};
  EXPECT_EQ(c.params(), expected);
}

TEST(CameraFormats, VispFrankaCameraFiles) {
  for (const char* folder : {"visp_handeye_eye_in_hand_franka", "visp_handeye_eye_to_hand_franka"}) {
    const auto path = kShared / folder / "franka_camera.xml";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not present";
    const Camera c = ReadCameraFile(path.string());
    EXPECT_EQ(c.width(), 640);
    EXPECT_EQ(c.height(), 480);
    EXPECT_EQ(c.fx(), 607.5931396484375);  // INDEX.md sections 11, 12
    EXPECT_EQ(c.fy(), 607.574951171875);
    EXPECT_EQ(c.cx(), 323.46282958984375);
    EXPECT_EQ(c.cy(), 243.25529479980469);
    EXPECT_TRUE(c.HasNoDistortion());
  }
}

TEST(CameraFormats, VispBothModelsPrefersDistortion) {
  // The layout visp-calibrate-camera writes: both models in one <camera>; ViSP's published
  // chessboard calibration (INDEX.md section 7).
  const std::string xml = R"(<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>557.2548501</px><py>561.1798321</py><u0>360.0793527</u0><v0>235.5204044</v0>
    </model>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>536.9842688</px><py>537.4209873</py><u0>344.1106726</u0><v0>235.1740228</v0>
      <kud>-0.2672795402</kud><kdu>0.3081199235</kdu>
    </model>
    <additional_information></additional_information>
  </camera>
</root>
)";
  const Camera c = CameraFromText(xml, CameraFormat::kVispXml, "cam.xml");
  EXPECT_EQ(c.fx(), 536.9842688);
  EXPECT_EQ(c.Param("k1"), -0.2672795402);
  EXPECT_EQ(c.Param("k2"), 0.0);
  // Our kdu is the least-squares fit of ViSP's approximate inverse over the image, so it fits at
  // least as well as ViSP's own (fitted on its calibration points only).
  const double kdu = VispKduFromK1(c);
  const auto inverse_error = [&](double k) {
    double sum = 0.0;
    for (int i = 0; i < 33; ++i) {
      for (int j = 0; j < 33; ++j) {
        const Eigen::Vector2d px(639.0 * i / 32, 479.0 * j / 32);
        const Eigen::Vector2d md((px.x() - c.cx()) / c.fx(), (px.y() - c.cy()) / c.fy());
        const auto m = c.NormalizedFromImage(px);  // none beyond the fold (8 corner pixels)
        if (m) sum += (*m - md * (1 + k * md.squaredNorm())).squaredNorm();
      }
    }
    return sum;
  };
  EXPECT_LE(inverse_error(kdu), inverse_error(0.3081199235));
  EXPECT_LT(inverse_error(kdu), 0.05 * inverse_error(0.0));
}

TEST(CameraFormats, BadInputNamesFileFieldAndLine) {
  const std::string good = CameraToText(FullOpenCv(), CameraFormat::kOpenCvYaml);
  const auto err = [](const std::string& text, CameraFormat f) {
    return ErrorOf([&] { CameraFromText(text, f, "cam.yml"); });
  };
  EXPECT_EQ(err(good + "colour: red\n", CameraFormat::kOpenCvYaml),
            "cam.yml:15: field 'colour': unknown key");
  EXPECT_EQ(err(good + "image_width: 640\n", CameraFormat::kOpenCvYaml),
            "cam.yml:15: field 'image_width': duplicate key");
  EXPECT_NE(err("%YAML:1.0\n---\nimage_width: [640\n", CameraFormat::kOpenCvYaml)
                .find("cam.yml: malformed YAML at line "),
            std::string::npos);
  std::string skew = good;
  skew.replace(skew.find("0.0000000000000000e+00"), 22, "1.5");
  EXPECT_NE(err(skew, CameraFormat::kOpenCvYaml).find("skew K[0][1] = 1.5 is not supported"),
            std::string::npos);
  std::string missing = good.substr(0, good.find("distortion_coefficients"));
  EXPECT_EQ(err(missing, CameraFormat::kOpenCvYaml), "cam.yml:3: top level: missing 'distortion_coefficients'");
  std::string nan = good;
  nan.replace(nan.find("data: [ ") + 8, 22, ".nan");
  EXPECT_NE(err(nan, CameraFormat::kOpenCvYaml).find("'.nan' is not a finite number"), std::string::npos);
  std::string tilted = good;
  tilted.replace(tilted.find("rows: 5"), 7, "rows: 14");
  tilted.replace(tilted.rfind(" ]"), 2, ", 0., 0., 0., 0., 0., 0., 0., 0.125, 0. ]");
  EXPECT_NE(err(tilted, CameraFormat::kOpenCvYaml).find("coefficient 12 = 0.125 (tilted sensor)"),
            std::string::npos);
  std::string fisheye5 = good;
  fisheye5.replace(fisheye5.find("camera_matrix"), 0, "fisheye_model: 1\n");
  EXPECT_NE(err(fisheye5, CameraFormat::kOpenCvYaml)
                .find("the fisheye (equidistant) model has 4 coefficients k1..k4, got 5"),
            std::string::npos);

  const std::string ros = CameraToText(FullOpenCv(), CameraFormat::kRosYaml);
  std::string equi = ros;
  equi.replace(equi.find("plumb_bob"), 9, "equidistant");
  EXPECT_NE(err(equi, CameraFormat::kRosYaml)
                .find("the fisheye (equidistant) model has 4 coefficients k1..k4, got 5"),
            std::string::npos);
  std::string kb4 = ros;
  kb4.replace(kb4.find("plumb_bob"), 9, "fisheye");
  EXPECT_NE(err(kb4, CameraFormat::kRosYaml).find("distortion model 'fisheye' is not supported"),
            std::string::npos);
  std::string four = ros;
  four.replace(four.find("cols: 5"), 7, "cols: 4");
  EXPECT_NE(err(four, CameraFormat::kRosYaml).find("expected rows x cols = 4 numbers, got 5"),
            std::string::npos);

  const std::string kalibr = CameraToText(Camera::OpenCv({.fx = 500, .fy = 500, .cx = 320,
                                                          .cy = 240, .k1 = 0.1, .width = 640,
                                                          .height = 480}),
                                          CameraFormat::kKalibrYaml);
  std::string two = kalibr;
  two += two.substr(0, two.size()).replace(0, 4, "cam1");
  EXPECT_NE(err(two, CameraFormat::kKalibrYaml).find("expected one camera, cam0 (this file holds 2)"),
            std::string::npos);
  std::string omni = kalibr;
  omni.replace(omni.find("pinhole"), 7, "omni");
  EXPECT_NE(err(omni, CameraFormat::kKalibrYaml).find("camera model 'omni' is not supported"),
            std::string::npos);
  std::string ds4 = kalibr;
  ds4.replace(ds4.find("pinhole"), 7, "ds");
  EXPECT_NE(err(ds4, CameraFormat::kKalibrYaml).find("expected [xi, alpha, fu, fv, pu, pv]"),
            std::string::npos);
  const std::string ds = CameraToText(Camera(CameraModelId::kDoubleSphere, 640, 480, {300, 300, 320, 240, -0.2, 0.6}),
                                      CameraFormat::kKalibrYaml);
  std::string ds_radtan = ds;
  ds_radtan.replace(ds_radtan.find("distortion_model: none"), 22, "distortion_model: radtan");
  EXPECT_NE(err(ds_radtan, CameraFormat::kKalibrYaml).find("camera model ds takes distortion model none"),
            std::string::npos);

  const std::string visp = CameraToText(Camera::OpenCv({.fx = 500, .fy = 500, .cx = 320, .cy = 240,
                                                        .k1 = 0.1, .width = 640, .height = 480}),
                                        CameraFormat::kVispXml);
  std::string kb = visp;
  kb.replace(kb.find("perspectiveProjWithDistortion"), 29, "ProjWithKannalaBrandtDistortion");
  EXPECT_NE(err(kb, CameraFormat::kVispXml).find("ProjWithKannalaBrandtDistortion is not supported"),
            std::string::npos);
  std::string nokdu = visp;
  nokdu.erase(nokdu.find("      <kdu>"), nokdu.find("</kdu>") + 7 - nokdu.find("      <kdu>"));
  EXPECT_NE(err(nokdu, CameraFormat::kVispXml).find("missing <kdu>"), std::string::npos);
  EXPECT_NE(err("<root><camera>", CameraFormat::kVispXml).find("cam.yml: malformed XML at line 1"),
            std::string::npos);

  const std::string xml = CameraToText(FullOpenCv(), CameraFormat::kOpenCvXml);
  std::string extra = xml;
  extra.replace(extra.find("</opencv_storage>"), 0, "<lens>wide</lens>\n");
  EXPECT_NE(err(extra, CameraFormat::kOpenCvXml).find("element <lens>: unknown element in <opencv_storage>"),
            std::string::npos);
}

TEST(CameraFormats, FormatNamesAndExtensions) {
  EXPECT_EQ(CameraFormatFromExtension("a/b.YML"), CameraFormat::kOpenCvYaml);
  EXPECT_EQ(CameraFormatFromExtension("b.yaml"), CameraFormat::kOpenCvYaml);
  EXPECT_EQ(CameraFormatFromExtension("b.xml"), CameraFormat::kOpenCvXml);
  EXPECT_EQ(CameraFormatFromExtension("b.json"), CameraFormat::kJson);
  EXPECT_EQ(CameraFormatFromExtension("b.txt"), std::nullopt);
  for (const char* name : {"json", "opencv-yaml", "opencv-xml", "ros", "visp", "kalibr"}) {
    EXPECT_EQ(CameraFormatName(*CameraFormatFromName(name)), name);
  }
  EXPECT_EQ(DetectCameraFormat("just text"), std::nullopt);
  EXPECT_EQ(DetectCameraFormat("<svg/>"), std::nullopt);
}

TEST(CameraFormats, ReadCameraFileRefusesUnknownAndHugeFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "eyeinhand_camera_formats_test";
  std::filesystem::create_directories(dir);
  const auto unknown = dir / "x.yml";
  std::ofstream(unknown) << "a: 1\n";
  EXPECT_NE(ErrorOf([&] { ReadCameraFile(unknown.string()); }).find("not a camera file of a known format"),
            std::string::npos);
  const auto huge = dir / "huge.yml";
  std::ofstream(huge) << std::string(2 << 20, ' ');
  EXPECT_NE(ErrorOf([&] { ReadCameraFile(huge.string()); }).find("too large for a camera file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadCameraFile((dir / "none.yml").string()); }).find("cannot open"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand
