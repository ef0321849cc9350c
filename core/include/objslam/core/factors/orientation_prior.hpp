#pragma once
// Factor 4, orientation prior (paper Eq. (3)):  r = Log(R_α^T R) / σ  (3-vector,
// components in the prior frame). The prior frame R_α is gravity aligned: its
// third column is world up, so sigma = (k_x, k_y, k_z) puts the large k_z on the
// rotation about world up (yaw free) and holds the tilt.
//
// Ellipsoid symmetry: R and R diag(±1,±1,±1) (det +1) describe the same
// ellipsoid, so eval_orientation_prior compares R with the one of
// R_α F, F in {I, diag(1,-1,-1), diag(-1,1,-1), diag(-1,-1,1)}, closest to R
// (chosen at the current R; the Jacobian is that of the chosen branch).
// Permutations are not symmetries (semi-axes differ): orientation_prior_target
// re-orders the initial quadric's axes so that axis k of the quadric goes with
// column k of R_α.
#include "objslam/core/factors/factor_params.hpp"
#include "objslam/core/factors/prior_eval.hpp"

namespace objslam {

/// Class codes of the priors table.
enum class OrientationCode : std::uint8_t {
  kVertical = 0,    ///< longest semi-axis along world up
  kHorizontal = 1,  ///< longest semi-axis in the world x-y plane
  kUncertain = 2,   ///< the initial axis closest to the x-y plane is projected onto it
};

struct OrientationTarget {
  Mat3 R_alpha = Mat3::Identity();  ///< world <- prior frame; column 2 = up
  Vec3 s = Vec3::Ones();            ///< initial semi-axes permuted to R_alpha's columns
  Mat3 R_init = Mat3::Identity();   ///< initial R, columns permuted/sign-fixed likewise (det +1)
  Vec3 sigma = Vec3::Ones();        ///< (k_x, k_y, k_z)
};

/// Orientation codes of the priors table (the paper's LLM answer: 0 vertical,
/// 1 horizontal, 2 uncertain), as stored in ClassPrior::orientation.
enum class PriorOrientation : std::uint8_t { kVertical = 0, kHorizontal = 1, kUncertain = 2 };

/// Builds the gravity-aligned target. Code 0: z = up carries the longest
/// semi-axis, x = the remaining axis with the larger horizontal component,
/// projected. Code 1: x = the longest axis projected on the x-y plane, z = up
/// carries the remaining axis closest to vertical. Code 2: y = the initial axis
/// closest to the x-y plane, Gram-Schmidt: y = normalise(r - (r^T w_z) w_z),
/// x = y × w_z, z = w_z carries the remaining axis closest to vertical.
/// In all cases y = z × x (right-handed). kInvalidInput for a bad quadric,
/// up vector or code.
Status orientation_prior_target(std::uint8_t code, const Quadric& initial, const Vec3& up_world,
                                const FactorParams& p, OrientationTarget* out);
/// Same with the default sigmas of FactorParams.
inline Status orientation_prior_target(std::uint8_t code, const Quadric& initial, const Vec3& up_world,
                                       OrientationTarget* out) {
  return orientation_prior_target(code, initial, up_world, FactorParams{}, out);
}

/// kInvalidInput for non-finite input, non-rotation R/R_alpha or sigma <= 0.
Status eval_orientation_prior(const Quadric& q, const Mat3& R_alpha, const Vec3& sigma, Prior3Eval* out);

}  // namespace objslam
