#pragma once
// Projection of a quadric to a dual conic (paper §III-A, Eq. (2)):
//     P = K [I | 0] T_cw,   T_cw = T_w_c^-1,   C* = P Q* P^T.
// Writing the quadric in the camera frame, Z_c = T_cw Z = [R_c t_c; 0 1],
//     C* = K (R_c S^2 R_c^T - t_c t_c^T) K^T,    S = diag(s).
// A dual conic normalised so that C*_22 = 1 is
//     Cn = [ c c^T - A   c ;  c^T   1 ]
// for the ellipse {x : (x - c)^T A^-1 (x - c) <= 1} with centre c and
// symmetric positive-definite shape A. Its tangent box is c -+ sqrt(diag A),
// i.e. x = u solves C00 - 2u C02 + u^2 C22 = 0 (y alike with C11, C12).
#include <Eigen/Core>

#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/status.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

/// Quadrics whose near side is closer than this to the camera plane z = 0
/// (metres) are reported as kBehindCamera (the conic blows up there).
inline constexpr double kMinDepth = 1e-6;

/// An ellipse in the image: centre c and shape A (2x2 SPD),
/// boundary (x - c)^T A^-1 (x - c) = 1.
struct Ellipse2 {
  Vec2 c = Vec2::Zero();
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  /// Point on the boundary at parameter theta: c + L (cos, sin), L = chol(A).
  Vec2 point(double theta) const;
  /// True when x is inside or on the ellipse.
  bool contains(const Vec2& x) const;
};

enum class ConicKind : std::uint8_t {
  kEllipse,     ///< real, non-degenerate ellipse
  kDegenerate,  ///< det(C*) == 0 (or non-finite)
  kOther,       ///< hyperbola, parabola or imaginary
};

/// Classifies a dual conic matrix (symmetric 3x3, any scale and sign).
ConicKind classify_dual_conic(const Mat3& C_dual);
/// Centre and shape of a dual conic; kNotEllipse unless it is a real ellipse,
/// kInvalidInput for non-finite input.
Status dual_conic_to_ellipse(const Mat3& C_dual, Ellipse2* e);
/// Tangent box of the dual conic (no image limits).
Status dual_conic_bounds(const Mat3& C_dual, Box* box);
/// Dual conic of an ellipse with centre, rotation angle (rad) and radii:
/// Z diag(r1^2, r2^2, -1) Z^T with Z the 2-D pose.
Mat3 ellipse_dual_conic(const Vec2& centre, double angle, const Vec2& radii);

/// P = K [I|0] T_cw (3x4).
Eigen::Matrix<double, 3, 4> projection_matrix(const Pose& T_w_c, const Intrinsics& K);
/// True when K is finite with fx, fy > 0 and width, height > 0.
bool intrinsics_valid(const Intrinsics& K);

/// Checks that q can be projected by the camera T_w_c (in this order):
/// kInvalidInput (non-finite, semi-axes out of range, bad K or rotation),
/// kCameraInside (camera centre inside or on the ellipsoid),
/// kBehindCamera (z_min <= kMinDepth: behind or crossing the plane z = 0).
Status check_projectable(const Pose& T_w_c, const Quadric& q, const Intrinsics& K);
/// check_projectable for inputs the caller has checked: q.valid(), T_w_c
/// finite with is_rotation(T_w_c.R), intrinsics_valid(K). Then it returns
/// what check_projectable returns (the tests after kInvalidInput's); the
/// solver checks each pose and quadric once per linearisation, not once per box.
Status check_projectable_validated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K);

/// Raw dual conic C* = P Q* P^T after check_projectable (not normalised).
Status project_quadric(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Mat3* C_dual);

}  // namespace objslam
