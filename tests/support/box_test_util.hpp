#pragma once
// The predicted box's Jacobians against central differences (geometry suites).
#include <catch2/catch.hpp>

#include <cmath>

#include "core_test_util.hpp"
#include "objslam/core/geometry/box.hpp"

namespace objslam::test {

/// max relative error of d box / d(pose, quadric) of predict_box (or the
/// untruncated variant) against central differences.
inline double jacobian_error(const Pose& T, const Quadric& q, const Intrinsics& K, bool truncated) {
  auto pred = [&](const Pose& Tp, const Quadric& qp) {
    Box b = Box::Zero();
    const Status st = truncated ? predict_box(Tp, qp, K, &b) : predict_box_untruncated(Tp, qp, K, &b);
    REQUIRE(st == Status::kOk);
    return Vec4(b);
  };
  Eigen::Matrix<double, 4, 6> Jx;
  Eigen::Matrix<double, 4, 9> Jq;
  Box b;
  const Status st = truncated ? predict_box(T, q, K, &b, &Jx, &Jq) : predict_box_untruncated(T, q, K, &b, &Jx, &Jq);
  REQUIRE(st == Status::kOk);
  const auto Nx = numeric_jacobian<4, 6>(T, [&](const Pose& Tp) { return pred(Tp, q); }, retract_pose);
  const auto Nq = numeric_jacobian<4, 9>(q, [&](const Quadric& qp) { return pred(T, qp); }, retract_quadric);
  return std::fmax(rel_err(Jx, Nx), rel_err(Jq, Nq));
}

}  // namespace objslam::test
