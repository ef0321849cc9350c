#pragma once
// Constant-velocity Kalman filter of one image box (the SORT track state).
//
// State x = (cx, cy, w, h, vcx, vcy, vw, vh): box centre, width and height in
// pixels and their velocities in pixels per frame. We track w and h (not
// SORT's area and aspect ratio) so that the model is linear and the four
// coordinates are decoupled: each is an independent (position, velocity)
// pair, which the test checks against hand-derived closed forms.
//   predict(dt):  x <- F x,  P <- F P F^T + dt Q,   F = [I dt I; 0 I],
//                 Q = diag(q_pos^2 I4, q_vel^2 I4)
//   update(z):    z = (cx, cy, w, h), H = [I4 0], R = r^2 I4,
//                 K = P H^T (H P H^T + R)^-1, x <- x + K (z - H x),
//                 P <- (I - K H) P (symmetrised)
// w and h are kept >= 1 px after every step. Fixed-size Eigen, no heap.
#include <Eigen/Core>

#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/status.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

class BoxKalman {
 public:
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  using Mat8 = Eigen::Matrix<double, 8, 8>;

  /// Starts at box b with zero velocity, P = diag(sp^2 I4, sv^2 I4).
  /// kInvalidInput for a non-finite or empty box (state unchanged).
  Status init(const Box& b, double sigma_pos_px, double sigma_vel_px, double q_pos_px, double q_vel_px,
              double r_px);
  Status init(const Box& b, const FrontendParams& p) {
    return init(b, p.kf_init_pos_sigma_px, p.kf_init_vel_sigma_px, p.kf_q_pos_px, p.kf_q_vel_px, p.kf_r_px);
  }
  /// Propagates dt frames (dt > 0, usually 1).
  void predict(double dt = 1.0);
  /// Fuses a measured box; kInvalidInput (no change) for a bad box.
  Status update(const Box& z);

  /// Current box estimate (xmin, ymin, xmax, ymax).
  Box box() const;
  const Vec8& state() const { return x_; }
  const Mat8& covariance() const { return P_; }

 private:
  void clamp_size();
  Vec8 x_ = Vec8::Zero();
  Mat8 P_ = Mat8::Identity();
  double q_pos2_ = 1, q_vel2_ = 1, r2_ = 1;
};

/// Box centre/size helpers: (cx, cy, w, h) <-> (xmin, ymin, xmax, ymax).
Eigen::Vector4d box_to_cxcywh(const Box& b);
Box cxcywh_to_box(const Eigen::Vector4d& c);

}  // namespace objslam
