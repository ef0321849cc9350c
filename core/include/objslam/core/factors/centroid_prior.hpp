#pragma once
// Factor 5, centroid prior (paper Eq. (3)): r = (t - t_α) / σ,
// Σ_t = k_t^2 diag(s_α)^2 (s_α the prior semi-axes, ascending).
#include "objslam/core/factors/prior_eval.hpp"

namespace objslam {

/// sigma = k_t s_α.
inline Vec3 centroid_prior_sigma(const Vec3& s_alpha, double k_t) { return k_t * s_alpha; }

/// kInvalidInput for non-finite input or sigma <= 0.
Status eval_centroid_prior(const Quadric& q, const Vec3& t_alpha, const Vec3& sigma, Prior3Eval* out);

}  // namespace objslam
