// Time-stamped pose streams: interpolation, clock offset between two unsynchronised streams, and
// alignment into pose pairs (hand-eye from a robot's pose stream and a tracker's or camera's).
//
// Interpolation at time t between the bracketing samples (t0, P0), (t1, P1), s = (t - t0) / (t1 - t0):
//   translation (1 - s) p0 + s p1,   rotation R0 Exp(s Log(R0^T R1))   (slerp).
// Clock offset: the angular speed |omega(t)| of a rigid body does not depend on the frame it is
// expressed in nor on a fixed transform between two bodies moving together (the hand's and the
// camera's relative rotations have equal angles, the AX = XB rotation constraint), so the offset is
// the lag maximising the normalised cross-correlation of the two streams' angular speeds, sampled
// on a uniform grid (parabolic refinement around the best lag).
// Convention: `offset` is added to stream b's time stamps to put them on stream a's clock: the
// pose b has at its time t matches the pose a has at t + offset.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct StampedPose {
  double time = 0.0;  // seconds
  Rigid3 pose;
};

// The pose at time t, or nullopt outside [front, back] or when the bracketing samples are more than
// max_gap seconds apart. `stream` must be sorted by strictly increasing time (checked by
// IsTimeSorted; not re-checked here).
std::optional<Rigid3> InterpolatePose(const std::vector<StampedPose>& stream, double t, double max_gap);
bool IsTimeSorted(const std::vector<StampedPose>& stream);

struct TimeOffsetOptions {
  double max_offset = 1.0;       // s: lags searched in [-max_offset, max_offset]
  double grid_step = 0.005;      // s: resampling period of the angular speeds
  double velocity_window = 0.2;  // s: angular speed from the rotation over this window (noise)
  double max_gap = 0.2;          // s: no resampled value across a larger gap of either stream
  bool IsValid(std::string* why = nullptr) const;
};

struct TimeOffsetResult : ResultStatus {
  double offset = 0.0;       // s, see the header comment
  double correlation = 0.0;  // normalised cross-correlation at the offset (1 = identical shapes)
  int overlap_samples = 0;   // grid samples compared at the offset
};

// kDegenerate when the streams do not overlap over enough motion (fewer than 20 grid samples, or
// no rotation), kInvalidInput for invalid options or streams whose times do not strictly increase,
// kOk otherwise.
TimeOffsetResult EstimateTimeOffset(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b,
                                    const TimeOffsetOptions& options = {});

// For every sample of b whose time + offset lies within a (bracketing gap <= max_gap): the pair
// (a interpolated at t + offset, b's pose), in b's order.
std::vector<std::pair<Rigid3, Rigid3>> AlignPoseStreams(const std::vector<StampedPose>& a,
                                                        const std::vector<StampedPose>& b, double offset,
                                                        double max_gap);

}  // namespace eyeinhand
