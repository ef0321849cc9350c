#include "objslam/core/frontend/gravity.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

namespace objslam {

const char* to_string(GravitySource s) {
  switch (s) {
    case GravitySource::kNone: return "none";
    case GravitySource::kGiven: return "given";
    case GravitySource::kAccelerometer: return "accelerometer";
    case GravitySource::kFloorPlane: return "floor plane";
    case GravitySource::kUser: return "user";
  }
  return "unknown";
}

Status gravity_from_accel(const Vec3* accel_cam, std::size_t n, const Pose& T_w_c, Vec3* up_w) {
  if (!accel_cam || n == 0 || !up_w || !T_w_c.allFinite()) return Status::kInvalidInput;
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!accel_cam[i].allFinite()) return Status::kInvalidInput;
    sum += accel_cam[i];
  }
  const Vec3 w = T_w_c.R * sum;
  const double norm = w.norm();
  if (!(norm > 1e-9 * static_cast<double>(n)) || !std::isfinite(norm)) return Status::kInvalidInput;
  *up_w = w / norm;
  return Status::kOk;
}

std::uint64_t FloorGravity::next() {
  // splitmix64: deterministic on every platform.
  std::uint64_t z = (rng_state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Status FloorGravity::estimate(const DepthView& depth, const Intrinsics& K, const Pose& T_w_c,
                              const FrontendParams& p, Vec3* up_w, FloorFit* fit) {
  if (!depth.valid() || !(K.fx > 0) || !(K.fy > 0) || !T_w_c.allFinite()) return Status::kInvalidInput;
  rng_state_ = p.gravity_seed;
  const std::size_t max_pts = static_cast<std::size_t>(
      p.gravity_max_points < 3 ? 3 : (p.gravity_max_points > static_cast<int>(kMaxGravityPoints)
                                          ? static_cast<int>(kMaxGravityPoints)
                                          : p.gravity_max_points));
  // Grid subsampling of the whole image.
  const double area = static_cast<double>(depth.width) * static_cast<double>(depth.height);
  int step = static_cast<int>(std::ceil(std::sqrt(area / static_cast<double>(max_pts))));
  if (step < 1) step = 1;
  while (static_cast<std::size_t>((depth.width + step - 1) / step) *
             static_cast<std::size_t>((depth.height + step - 1) / step) > max_pts)
    ++step;
  std::size_t n = 0;
  for (int v = step / 2; v < depth.height; v += step)
    for (int u = step / 2; u < depth.width; u += step) {
      const double z = depth.at(u, v);
      if (!(z >= p.depth_min_m && z <= p.depth_max_m)) continue;
      pts_[n] = Vec3((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
      taken_[n] = 0;
      ++n;
    }
  if (n < 3) return Status::kNotFound;
  const std::size_t min_inliers = static_cast<std::size_t>(
      std::ceil(p.gravity_min_inlier_fraction * static_cast<double>(n)));
  const Vec3 up_cam(0, -1, 0);
  bool have = false;
  FloorFit best;
  for (int plane = 0; plane < kFloorPlanes; ++plane) {
    std::size_t best_count = 0;
    Vec3 best_n = Vec3::Zero();
    double best_d = 0;
    for (int it = 0; it < p.gravity_ransac_iterations; ++it) {
      const std::size_t a = static_cast<std::size_t>(next() % n);
      const std::size_t b = static_cast<std::size_t>(next() % n);
      const std::size_t c = static_cast<std::size_t>(next() % n);
      if (a == b || b == c || a == c || taken_[a] || taken_[b] || taken_[c]) continue;
      Vec3 nn = (pts_[b] - pts_[a]).cross(pts_[c] - pts_[a]);
      const double len = nn.norm();
      if (!(len > 1e-9)) continue;
      nn /= len;
      const double d = -nn.dot(pts_[a]);
      std::size_t count = 0;
      for (std::size_t k = 0; k < n; ++k)
        if (!taken_[k] && std::fabs(nn.dot(pts_[k]) + d) <= p.gravity_inlier_m) ++count;
      if (count > best_count) {
        best_count = count;
        best_n = nn;
        best_d = d;
      }
    }
    if (best_count < min_inliers || best_count < 3) break;
    // Least-squares refinement on the inliers; mark them taken.
    Vec3 mean = Vec3::Zero();
    std::size_t cnt = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (!taken_[k] && std::fabs(best_n.dot(pts_[k]) + best_d) <= p.gravity_inlier_m) {
        mean += pts_[k];
        ++cnt;
      }
    mean /= static_cast<double>(cnt);
    Mat3 C = Mat3::Zero();
    for (std::size_t k = 0; k < n; ++k)
      if (!taken_[k] && std::fabs(best_n.dot(pts_[k]) + best_d) <= p.gravity_inlier_m) {
        const Vec3 e = pts_[k] - mean;
        C += e * e.transpose();
        taken_[k] = 1;
      }
    Eigen::SelfAdjointEigenSolver<Mat3> es(C);
    Vec3 nn = es.eigenvectors().col(0);
    if (!nn.allFinite() || !(nn.norm() > 0.5)) nn = best_n;
    nn.normalize();
    double off = -nn.dot(mean);
    // Orient the normal towards the camera (camera on the positive side).
    if (off < 0) {
      nn = -nn;
      off = -off;
    }
    // A floor is below the camera: its up normal points along the camera's -y.
    const double cosang = nn.dot(up_cam);
    if (!(cosang > 0)) continue;
    const double ang = std::acos(std::fmin(1.0, cosang)) * 180.0 / M_PI;
    if (ang > p.gravity_max_angle_deg) continue;
    if (!have || ang < best.angle_deg) {
      have = true;
      best.normal_c = nn;
      best.offset = off;
      best.inliers = static_cast<int>(cnt);
      best.points = static_cast<int>(n);
      best.angle_deg = ang;
    }
  }
  if (!have) return Status::kNotFound;
  if (fit) *fit = best;
  if (up_w) *up_w = (T_w_c.R * best.normal_c).normalized();
  return Status::kOk;
}

void GravityEstimator::reset() {
  accel_sum_.setZero();
  accel_n_ = 0;
  floor_sum_.setZero();
  floor_n_ = 0;
}

void GravityEstimator::add_accel(const Vec3& accel_cam, const Pose& T_w_c) {
  if (!accel_cam.allFinite() || !T_w_c.allFinite()) return;
  accel_sum_ += T_w_c.R * accel_cam;
  ++accel_n_;
}

Status GravityEstimator::add_floor(const DepthView& depth, const Intrinsics& K, const Pose& T_w_c,
                                   const FrontendParams& p) {
  if (floor_n_ >= p.gravity_floor_fits) return Status::kOk;
  Vec3 up = Vec3::Zero();
  const Status st = floor_.estimate(depth, K, T_w_c, p, &up, nullptr);
  if (st != Status::kOk) return st;
  floor_sum_ += up;
  ++floor_n_;
  return Status::kOk;
}

Vec3 GravityEstimator::up(const FrontendParams& p, GravitySource* src) const {
  if (accel_n_ > 0 && accel_sum_.norm() > 1e-9) {
    if (src) *src = GravitySource::kAccelerometer;
    return accel_sum_.normalized();
  }
  if (floor_n_ > 0 && floor_sum_.norm() > 1e-9) {
    if (src) *src = GravitySource::kFloorPlane;
    return floor_sum_.normalized();
  }
  Vec3 u(p.user_up_w[0], p.user_up_w[1], p.user_up_w[2]);
  if (!u.allFinite() || !(u.norm() > 1e-9)) u = Vec3(0, 0, 1);
  if (src) *src = GravitySource::kUser;
  return u.normalized();
}

}  // namespace objslam
