#pragma once
// Landmark initialisation (paper §III-C/D): the first quadric of a new
// landmark, its initial size s_o and its centroid measurement t_alpha.
//
// RGB-D (init_from_depth): the box is sampled on a grid (at most
// depth_max_samples <= kMaxDepthSamples pixels, into a caller-owned fixed
// DepthScratch); invalid depths (0, NaN, outside [depth_min_m, depth_max_m])
// are dropped; an interquartile-range filter keeps [Q1 - k IQR, Q3 + k IQR].
// With z̄ the mean and z_min the minimum of the kept depths (the visible
// front surface):
//   s_width  = (xmax - xmin) / 2 * z̄ / fx,   s_height = (ymax - ymin) / 2 * z̄ / fy
//   s_depth  = max(z̄ - z_min, d),  d = min(length, width) / 2 of the class
//              prior (else s_width): the expected depth extent
//   centroid  t = T_w_c * ((z_min + s_depth) K^-1 (u_c, v_c, 1)),  (u_c, v_c) the box centre
// (each semi-axis at least min_semi_axis_m). Boxes within border_margin_px of
// the image border are refused (the object is cut off): kOutsideImage, unless
// allow_border (then the visible part gives the centroid and a lower bound of
// the size, which the size prior corrects in the solver).
//
// Monocular (init_from_prior): the distance follows from the box's apparent
// size and the class prior, z = mean(fy H / h_px, fx (L + W)/2 / w_px); the
// semi-axes are the prior's (L/2, W/2, H/2). Without a prior the size is
// measurement-only: the larger box side is taken as default_object_size_m.
// triangulate_rays() gives the centroid from two box-centre rays once a track
// has enough parallax.
//
// Rotation: the camera's, gravity-rectified. The quadric frame is
//   x = the camera's x made horizontal, z = world up, y = z × x (the camera's
//   viewing direction made horizontal),
// so s = (s_width, s_depth, s_height). orientation_prior_target() re-orders the
// axes per class code later. Pixel convention: pixel (u, v) (integer indices)
// is the ray ((u - cx)/fx, (v - cy)/fy, 1).
#include <array>
#include <cstdint>

#include "objslam/core/frontend/frontend_params.hpp"
#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/status.hpp"
#include "objslam/core/types.hpp"

namespace objslam {

struct ClassPrior;

inline constexpr std::size_t kMaxDepthSamples = 4096;

/// Fixed-size scratch buffer for the depth samples of one box.
struct DepthScratch {
  std::array<double, kMaxDepthSamples> z{};
};

struct DepthStats {
  double mean = 0, min = 0, q1 = 0, q3 = 0;
  int sampled = 0;  ///< pixels looked at
  int valid = 0;    ///< with a valid depth
  int kept = 0;     ///< after the IQR filter
};

enum class InitSource : std::uint8_t {
  kDepth,        ///< RGB-D single frame
  kClassPrior,   ///< monocular, distance from the class size prior
  kDefaultSize,  ///< monocular, no prior: measurement-only size (default_object_size_m)
  kTriangulated  ///< monocular, centroid triangulated from two views; size as the two above
};
const char* to_string(InitSource s);

struct InitResult {
  Quadric q;                   ///< the initial quadric (world)
  Vec3 s_o = Vec3::Ones();     ///< initial semi-axes (= q.s)
  Vec3 t_alpha = Vec3::Zero(); ///< centroid measurement (world)
  InitSource source = InitSource::kDepth;
  double distance = 0;         ///< z-depth of the centroid in the camera
  DepthStats stats;
};

/// True when any side of b lies within margin_px of the image border.
bool box_touches_border(const Box& b, const Intrinsics& K, double margin_px);

/// Depth statistics of the pixels inside b (see the file comment).
/// kNotFound when fewer than depth_min_samples valid depths; kInvalidInput for bad input.
Status box_depth_stats(const Box& b, const DepthView& depth, const FrontendParams& p, DepthScratch* scratch,
                       DepthStats* out);

/// Samples of the central patch of box_center_depth: a 7 x 7 grid.
inline constexpr int kCenterDepthGrid = 7;

/// The surface depth on the box centre's ray (factors/depth_obs.hpp): the
/// median of the valid depths (within [depth_min_m, depth_max_m]) on a
/// kCenterDepthGrid^2 grid over the central tenth of the box (half-extents
/// 5 % of its sides, at least 1 px), rounded to pixels. A median, because a
/// patch near an edge of the object mixes two surfaces; a patch, because one
/// pixel's depth is noisy and may be missing. kNotFound when not more than
/// half of the samples are valid; kInvalidInput for bad input. Fixed-size,
/// no allocation.
Status box_center_depth(const Box& b, const DepthView& depth, const FrontendParams& p, double* z);

/// The gravity-rectified quadric frame for a camera rotation (see the file comment).
Mat3 gravity_rectified_rotation(const Mat3& R_w_c, const Vec3& up_w);

/// Camera-frame point of pixel (u, v) at z-depth z.
inline Vec3 backproject(const Intrinsics& K, double u, double v, double z) {
  return Vec3((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
}

/// Distance of an object's centroid along the box-centre ray from the depth
/// statistics of its box (the front surface): z_min + s_depth (see above).
double depth_centroid_distance(const DepthStats& st, const Box& box, const Intrinsics& K, const ClassPrior* prior,
                               const FrontendParams& p, double* s_depth = nullptr);

/// RGB-D initialisation. Errors: kInvalidInput (bad box/pose/intrinsics/up),
/// kOutsideImage (box touches the border margin), kNotFound (too few valid
/// depths). On error *out is untouched.
Status init_from_depth(const Box& box, const DepthView& depth, const Intrinsics& K, const Pose& T_w_c,
                       const Vec3& up_w, const FrontendParams& p, DepthScratch* scratch, InitResult* out,
                       const ClassPrior* prior = nullptr,
                       bool allow_border = false);

/// Monocular initialisation from the class prior (nullptr: measurement-only size).
/// With centroid_w != nullptr the centroid is that point (triangulated) and the
/// size follows from the box at its depth. Errors as init_from_depth (no kNotFound).
Status init_from_prior(const Box& box, const Intrinsics& K, const Pose& T_w_c, const Vec3& up_w,
                       const ClassPrior* prior, const FrontendParams& p, InitResult* out,
                       const Vec3* centroid_w = nullptr);

/// Midpoint of the closest points of two rays (origins o, directions d, world),
/// when the baseline |o2 - o1| >= min_baseline_m, the angle between the rays
/// >= min_angle_deg and the point lies in front of both origins.
bool triangulate_rays(const Vec3& o1, const Vec3& d1, const Vec3& o2, const Vec3& d2, double min_baseline_m,
                      double min_angle_deg, Vec3* p);

}  // namespace objslam
