#pragma once
// Factor 3, size prior (paper Eq. (3)) in log-normal form:
//     r_k = log((P_s s)_k / ŝ_α,k) / λ_k,   λ_k = log(1 + σ_k / ŝ_α,k),
// which equals the paper's (P_s s - ŝ_α) / σ to first order at the target but
// cannot be satisfied by a collapsing axis: the linear form costs a semi-axis
// shrunk to 0 only (ŝ/σ)^2/2 = 2 (k_s = 0.5), so a few box factors that are
// indifferent to an unobserved axis flattened it to 1 mm (demo's potted
// plant, 0.0009 m; fr2_desk landmarks below 1 mm); the log form costs 0.25 ŝ
// already 5.9 and 0.01 ŝ 129.
//
// P_s sorts the semi-axes ascending (permutation chosen at the current s, ties
// broken by index, so it is deterministic); ŝ_α = p s_α + (1 - p) s_o with
// s_α = sorted(length, width, height)/2 from the priors table, s_o the sorted
// initial size and p the detector confidence; Σ_s = k_s^2 diag(s_α)^2.
#include <array>

#include "objslam/core/factors/prior_eval.hpp"

namespace objslam {

/// Ascending permutation of v: v(perm[0]) <= v(perm[1]) <= v(perm[2]).
std::array<int, 3> sort_permutation(const Vec3& v);
/// v sorted ascending.
Vec3 sorted3(const Vec3& v);
/// s_α = sorted(length, width, height) / 2 (metres).
Vec3 prior_semi_axes(double length, double width, double height);

struct SizePriorTarget {
  Vec3 s_hat = Vec3::Ones();  ///< ŝ_α, ascending
  Vec3 sigma = Vec3::Ones();  ///< k_s s_α
  Vec3 s_alpha = Vec3::Ones();  ///< s_α in the layout of s_hat (the class prior alone)
};
/// ŝ_α = p s_α + (1-p) s_o (p clamped to [0,1]), sigma = k_s s_α.
/// Both inputs are sorted ascending by this function (callers may pass any order).
SizePriorTarget size_prior_target(const Vec3& s_alpha, const Vec3& s_o, double p, double k_s);

/// Gravity-aligned form, for a landmark whose axis 2 is held along world up
/// by the orientation prior and whose class knows its vertical extent (codes
/// vertical / horizontal): axis 2 is compared with the prior's height and
/// only the two horizontal axes are sorted. Inputs are (horizontal,
/// horizontal, up) in any horizontal order; the result holds the horizontal
/// targets ascending, then the height. Sorting all three let an unobserved
/// depth axis take the height's slot: the demo's refrigerator, seen from one
/// side, grew a 1.0 m horizontal semi-axis (prior 0.35, height 0.875).
SizePriorTarget size_prior_target_up(const Vec3& s_alpha_hhu, const Vec3& s_o_hhu, double p, double k_s);

/// The quadric axis matched with each target entry of the size prior: all
/// three sorted, or (up_axis) the two horizontal ones sorted and axis 2 last.
std::array<int, 3> size_prior_permutation(const Vec3& s, bool up_axis);

/// kInvalidInput for non-finite input, sigma <= 0 or a semi-axis <= 0.
/// up_axis: the gravity-aligned form (targets from size_prior_target_up):
/// quadric axis 2 goes with entry 2, axes 0 and 1 are sorted.
Status eval_size_prior(const Quadric& q, const Vec3& s_hat_sorted, const Vec3& sigma, Prior3Eval* out,
                       bool up_axis = false);

}  // namespace objslam
