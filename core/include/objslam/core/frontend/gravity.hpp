#pragma once
// Gravity ("up" in the world frame) for the gravity-aligned orientation prior
// and the gravity-rectified initial rotation. Never from ground truth.
// Sources, in order of preference:
//  1. accelerometer: the mean specific force of samples given in the camera
//     frame (at rest an accelerometer measures +g pointing UP, away from the
//     Earth), rotated to the world by each sample's camera pose;
//  2. a floor plane fitted to the depth image: up to kFloorPlanes planes by
//     sequential RANSAC (seeded, deterministic) on at most kMaxGravityPoints
//     back-projected pixels; among planes with enough inliers that lie below
//     the camera, the one whose normal is closest to the camera's -y axis
//     (camera y points down), within gravity_max_angle_deg;
//  3. the user-given FrontendParams::user_up_w.
// Pixel convention: pixel (u, v) (integer indices) is the ray
// ((u - cx)/fx, (v - cy)/fy, 1), the same as in init.hpp.
#include <array>
#include <cstdint>

#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/status.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

inline constexpr std::size_t kMaxGravityPoints = 2048;
inline constexpr int kFloorPlanes = 3;

enum class GravitySource : std::uint8_t { kNone, kGiven, kAccelerometer, kFloorPlane, kUser };
const char* to_string(GravitySource s);

/// Mean of n accelerometer samples (camera frame) rotated to the world by T_w_c,
/// normalised. kInvalidInput for n == 0, non-finite or (near) zero mean.
Status gravity_from_accel(const Vec3* accel_cam, std::size_t n, const Pose& T_w_c, Vec3* up_w);

struct FloorFit {
  Vec3 normal_c = Vec3::Zero();  ///< unit floor normal in the camera frame, pointing up (towards the camera)
  double offset = 0;             ///< plane n.p + offset = 0 (camera frame); offset = camera height > 0
  int inliers = 0;
  int points = 0;
  double angle_deg = 0;          ///< angle between normal_c and the camera's -y axis
};

/// Floor-plane gravity estimator; owns its point buffer (no heap).
class FloorGravity {
 public:
  /// One fit on this depth image. kNotFound when no plane qualifies,
  /// kInvalidInput for a bad depth view / intrinsics / pose. up_w may be nullptr.
  Status estimate(const DepthView& depth, const Intrinsics& K, const Pose& T_w_c, const FrontendParams& p,
                  Vec3* up_w, FloorFit* fit = nullptr);

 private:
  std::array<Vec3, kMaxGravityPoints> pts_{};
  std::array<std::uint8_t, kMaxGravityPoints> taken_{};
  std::uint64_t rng_state_ = 0;
  std::uint64_t next();
};

/// Combines the sources over a sequence (accumulated means of each source).
class GravityEstimator {
 public:
  void reset();
  void add_accel(const Vec3& accel_cam, const Pose& T_w_c);
  /// Runs one floor fit (only until gravity_floor_fits fits succeeded) and accumulates it.
  Status add_floor(const DepthView& depth, const Intrinsics& K, const Pose& T_w_c, const FrontendParams& p);
  bool want_floor(const FrontendParams& p) const { return accel_n_ == 0 && floor_n_ < p.gravity_floor_fits; }
  /// Best estimate: accelerometer, else floor, else the user vector (normalised; (0,0,1) if invalid).
  Vec3 up(const FrontendParams& p, GravitySource* src = nullptr) const;

 private:
  Vec3 accel_sum_ = Vec3::Zero();
  int accel_n_ = 0;
  Vec3 floor_sum_ = Vec3::Zero();
  int floor_n_ = 0;
  FloorGravity floor_;
};

}  // namespace objslam
