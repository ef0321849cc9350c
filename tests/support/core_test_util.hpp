#pragma once
// Helpers of the core suites: the cameras they use, seeded random inputs and
// central differences on the manifolds (pose: right perturbation, quadric:
// retract).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/types.hpp"

namespace objslam::test {

/// A pinhole camera.
inline Intrinsics pinhole(double fx, double fy, double cx, double cy, int width, int height) {
  Intrinsics K;
  K.fx = fx;
  K.fy = fy;
  K.cx = cx;
  K.cy = cy;
  K.width = width;
  K.height = height;
  return K;
}
/// TUM's 640x480 camera of the geometry and factor suites (fx = fy = 525).
inline Intrinsics ref_K() { return pinhole(525, 525, 320, 240, 640, 480); }
/// The 320x240 camera of the front-end suites, focal length f.
inline Intrinsics small_K(double f) { return pinhole(f, f, 159.5, 119.5, 320, 240); }
/// A metric float depth image of K's size over d (row-major, no padding).
inline DepthView metres_view(const float* d, const Intrinsics& K) {
  DepthView dv;
  dv.kind = DepthView::Kind::kMetresF32;
  dv.data = d;
  dv.width = K.width;
  dv.height = K.height;
  dv.stride_bytes = static_cast<std::size_t>(K.width) * sizeof(float);
  return dv;
}

struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
  /// One draw per statement, z first: GCC evaluates the arguments of one
  /// call right to left on x86-64 and left to right on aarch64.
  Vec3 vec(double a, double b) {
    const double z = uni(a, b), y = uni(a, b), x = uni(a, b);
    return Vec3(x, y, z);
  }
  Mat3 rot(double max_angle = M_PI) {
    Vec3 ax = vec(-1, 1);
    while (ax.norm() < 1e-3) ax = vec(-1, 1);
    return so3::Exp(ax.normalized() * uni(0.0, max_angle));
  }
};

/// Central differences of f : manifold -> R^M at x, perturbed by retract(x, h e_k).
template <int M, int N, typename X, typename F, typename Retract>
Eigen::Matrix<double, M, N> numeric_jacobian(const X& x, F f, Retract retract, double h = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, N, 1> d = Eigen::Matrix<double, N, 1>::Zero();
    // Central differences at h and h/2 combined by Richardson extrapolation
    // (error O(h^4) instead of O(h^2)): the numeric twin must be accurate
    // enough that the comparison tests the analytic Jacobian, on x86-64 and
    // on aarch64 (whose Eigen kernels round differently, with FMA).
    auto central = [&](double step) {
      d.setZero();
      d(k) = step;
      const Eigen::Matrix<double, M, 1> fp = f(retract(x, d));
      const Eigen::Matrix<double, M, 1> fm = f(retract(x, Eigen::Matrix<double, N, 1>(-d)));
      return Eigen::Matrix<double, M, 1>((fp - fm) / (2.0 * step));
    };
    J.col(k) = (4.0 * central(0.5 * h) - central(h)) / 3.0;
  }
  return J;
}

/// max |A - B| / (1 + max |B|): a relative error robust to zero entries.
template <typename A, typename B>
double rel_err(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

/// The manifolds' retractions as plain functions, for numeric_jacobian.
inline Pose retract_pose(const Pose& T, const Vec6& d) { return se3::retract(T, d); }
inline Quadric retract_quadric(const Quadric& q, const Vec9& d) { return retract(q, d); }

}  // namespace objslam::test
