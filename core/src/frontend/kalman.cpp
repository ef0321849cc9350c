#include "objslam/core/frontend/kalman.hpp"

#include <Eigen/LU>
#include <cmath>

namespace objslam {

Eigen::Vector4d box_to_cxcywh(const Box& b) {
  return Eigen::Vector4d(0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3]), b[2] - b[0], b[3] - b[1]);
}

Box cxcywh_to_box(const Eigen::Vector4d& c) {
  return Box(c[0] - 0.5 * c[2], c[1] - 0.5 * c[3], c[0] + 0.5 * c[2], c[1] + 0.5 * c[3]);
}

static bool good_box(const Box& b) { return b.allFinite() && b[2] > b[0] && b[3] > b[1]; }

Status BoxKalman::init(const Box& b, double sigma_pos_px, double sigma_vel_px, double q_pos_px, double q_vel_px,
                       double r_px) {
  if (!good_box(b) || !(sigma_pos_px > 0) || !(sigma_vel_px > 0) || !(q_pos_px >= 0) || !(q_vel_px >= 0) ||
      !(r_px > 0) || !std::isfinite(sigma_pos_px + sigma_vel_px + q_pos_px + q_vel_px + r_px))
    return Status::kInvalidInput;
  x_.setZero();
  x_.head<4>() = box_to_cxcywh(b);
  P_.setZero();
  for (int i = 0; i < 4; ++i) {
    P_(i, i) = sigma_pos_px * sigma_pos_px;
    P_(i + 4, i + 4) = sigma_vel_px * sigma_vel_px;
  }
  q_pos2_ = q_pos_px * q_pos_px;
  q_vel2_ = q_vel_px * q_vel_px;
  r2_ = r_px * r_px;
  return Status::kOk;
}

void BoxKalman::predict(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) return;
  Mat8 F = Mat8::Identity();
  for (int i = 0; i < 4; ++i) F(i, i + 4) = dt;
  x_ = F * x_;
  Mat8 Pn = F * P_ * F.transpose();
  for (int i = 0; i < 4; ++i) {
    Pn(i, i) += dt * q_pos2_;
    Pn(i + 4, i + 4) += dt * q_vel2_;
  }
  P_ = 0.5 * (Pn + Pn.transpose());
  clamp_size();
}

Status BoxKalman::update(const Box& zb) {
  if (!good_box(zb)) return Status::kInvalidInput;
  const Eigen::Vector4d z = box_to_cxcywh(zb);
  const Eigen::Matrix4d S = P_.topLeftCorner<4, 4>() + r2_ * Eigen::Matrix4d::Identity();
  const Eigen::Matrix<double, 8, 4> PHt = P_.leftCols<4>();
  const Eigen::Matrix<double, 8, 4> K = PHt * S.inverse();
  const Vec8 xn = x_ + K * (z - x_.head<4>());
  Mat8 IKH = Mat8::Identity();
  IKH.leftCols<4>() -= K;
  const Mat8 Pn = IKH * P_;
  if (!xn.allFinite() || !Pn.allFinite()) return Status::kIllConditioned;
  x_ = xn;
  P_ = 0.5 * (Pn + Pn.transpose());
  clamp_size();
  return Status::kOk;
}

void BoxKalman::clamp_size() {
  if (x_[2] < 1.0) x_[2] = 1.0;
  if (x_[3] < 1.0) x_[3] = 1.0;
}

Box BoxKalman::box() const { return cxcywh_to_box(x_.head<4>()); }

}  // namespace objslam
