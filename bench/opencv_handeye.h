// OpenCV's cv::calibrateHandEye on eyeinhand poses, for the hand-eye benchmarks (peer only).
#pragma once

#ifdef EYEINHAND_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <span>
#include <vector>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"

namespace eyeinhand::bench {

// OpenCV's hand-eye methods, with the names the benchmarks' tables print.
struct OpenCvHandEyeMethod {
  const char* name;
  cv::HandEyeCalibrationMethod method;
};
inline constexpr OpenCvHandEyeMethod kOpenCvHandEyeMethods[] = {
    {"opencv TSAI", cv::CALIB_HAND_EYE_TSAI},       {"opencv PARK", cv::CALIB_HAND_EYE_PARK},
    {"opencv HORAUD", cv::CALIB_HAND_EYE_HORAUD},   {"opencv ANDREFF", cv::CALIB_HAND_EYE_ANDREFF},
    {"opencv DANIILIDIS", cv::CALIB_HAND_EYE_DANIILIDIS}};

// gripper2base = base_from_wrist (eye-to-hand: its inverse, OpenCV's documented eye-to-hand use,
// giving cam2base), target2cam = cam_from_object. False when OpenCV throws or returns no rotation.
inline bool OpenCvHandEye(std::span<const HandEyePose> poses, cv::HandEyeCalibrationMethod method,
                          HandEyeMount mount, Rigid3* x) {
  auto to_cv = [](const auto& e) {
    cv::Mat m;
    cv::eigen2cv(e, m);
    return m;
  };
  std::vector<cv::Mat> rg, tg, rc, tc;
  for (const HandEyePose& p : poses) {
    const Rigid3 a = mount == HandEyeMount::kEyeToHand ? p.base_from_wrist.Inverse() : p.base_from_wrist;
    rg.push_back(to_cv(a.rotation));
    tg.push_back(to_cv(a.translation));
    rc.push_back(to_cv(p.cam_from_object->rotation));
    tc.push_back(to_cv(p.cam_from_object->translation));
  }
  cv::Mat r, t;
  try {
    cv::calibrateHandEye(rg, tg, rc, tc, r, t, method);
  } catch (const cv::Exception&) {
    return false;
  }
  Eigen::Matrix3d rr;
  Eigen::Vector3d tt;
  cv::cv2eigen(r, rr);
  cv::cv2eigen(t, tt);
  *x = Rigid3(rr, tt);
  return IsRigid(x->rotation, 1e-6) && x->translation.allFinite();
}

}  // namespace eyeinhand::bench
#endif
