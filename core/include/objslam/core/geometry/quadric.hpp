#pragma once
// Quadric landmarks (paper §III-A): an ellipsoid with pose Z = [R t; 0 1]
// (world <- quadric) and semi-axes s. Dual quadric
//     Q* = Z diag(s1^2, s2^2, s3^2, -1) Z^T.
// Tangent space (9-vector, order theta, t, s as in the paper's q = (θ, t, s)):
//     R <- R Exp(dtheta), t <- t + dt, s <- s + ds.
#include <cstdint>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/status.hpp"

namespace objslam {

/// Semi-axes outside [kMinSemiAxis, kMaxSemiAxis] (metres) make a quadric
/// invalid (kInvalidInput): they are not objects, only numerical trouble.
inline constexpr double kMinSemiAxis = 1e-4;
inline constexpr double kMaxSemiAxis = 1e3;
/// Tolerance on |R^T R - I| (max abs entry) for a rotation to count as valid.
inline constexpr double kRotationTolerance = 1e-6;

/// True when R is finite and orthonormal with det +1 (within kRotationTolerance).
bool is_rotation(const Mat3& R);

/// What the semi-axes bound. A table or a desk is a box, not an ellipsoid:
/// its image box is the box of its eight projected corners, which from an
/// oblique view is up to sqrt(2) wider than the box of the inscribed
/// ellipsoid's outline. Fitting an ellipsoid to those boxes inflates it and
/// moves its centre towards the cameras (docs/GEOMETRY.md, "Box-shaped
/// landmarks"). The 9 parameters and their tangent space are the same for
/// both; only the projection, the depth range, containment and the bounds
/// differ. A landmark's shape is fixed when it is created.
enum class QuadricShape : std::uint8_t {
  kEllipsoid = 0,  ///< s are the ellipsoid's semi-axes (the paper's quadric)
  kBox = 1,        ///< s are the half-extents of a box in the same frame
};

struct Quadric {
  Mat3 R = Mat3::Identity();  ///< world <- quadric rotation
  Vec3 t = Vec3::Zero();      ///< centroid in the world
  Vec3 s = Vec3::Ones();      ///< semi-axis lengths (metres), > 0
  QuadricShape shape = QuadricShape::kEllipsoid;

  Pose pose() const { return Pose{R, t}; }
  bool allFinite() const { return R.allFinite() && t.allFinite() && s.allFinite(); }
  /// Valid as a landmark: finite, R a rotation, semi-axes in [kMinSemiAxis, kMaxSemiAxis].
  bool valid() const;
  bool is_box() const { return shape == QuadricShape::kBox; }
  /// Dual quadric matrix Q* (4x4, symmetric) of the ellipsoid (also for a box:
  /// its inscribed ellipsoid).
  Mat4 dual() const;
  /// Point quadric Q = Z^-T diag(1/s1^2, 1/s2^2, 1/s3^2, -1) Z^-1 (x^T Q x <= 0 inside).
  Mat4 matrix() const;
  /// True when point p (world) is inside or on the ellipsoid (the box).
  bool contains(const Vec3& p) const;
  /// Axis-aligned world bounds (exact: t_k +- |row_k(R S)|, 2-norm for an
  /// ellipsoid, 1-norm for a box).
  void bounds(Vec3* lo, Vec3* hi) const;
};

/// q (+) delta, see the tangent convention above (the shape is q's).
Quadric retract(const Quadric& q, const Vec9& delta);
/// Inverse of retract: retract(q0, local(q0, q1)) == q1.
Vec9 local(const Quadric& q0, const Quadric& q1);

/// Depth range [z_min, z_max] of the ellipsoid (box) along the camera's +z
/// axis (camera pose T_w_c): z_c(centre) -+ |S R_c^T e_z| (2-norm; 1-norm for
/// a box: its nearest and farthest corner).
void depth_range(const Pose& T_w_c, const Quadric& q, double* z_min, double* z_max);

}  // namespace objslam
