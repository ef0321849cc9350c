#pragma once
// Predicted bounding box β(x, q) of a quadric (paper §III-A) with truncation
// at the image border, the border mask of measured boxes, and 2-D IoU.
//
// Image region: [0, width] x [0, height] in continuous pixel coordinates.
// Truncation: when the projected ellipse crosses the image border, the
// predicted box is the bounding box of (filled ellipse ∩ image), computed from
// candidate points only: real ellipse/border-segment intersections
// (discriminant strictly positive, never clamped), the four tangent points of
// the ellipse that lie inside the image, and image corners inside the ellipse.
// Each candidate is a closed-form function of the conic, so the box has exact
// Jacobians (corners contribute zero). This avoids gtsam_quadrics'
// smartBounds defect (issue #23), see docs/GEOMETRY.md.
#include <array>

#include "objslam/core/geometry/conic.hpp"

namespace objslam {

/// Which sides (xmin, ymin, xmax, ymax) of a measured box carry information.
struct BoxMask {
  std::array<bool, 4> use{true, true, true, true};  ///< false = side masked (touches border)
  int count() const { return int(use[0]) + int(use[1]) + int(use[2]) + int(use[3]); }
};

/// Masks every side of `measured` within margin_px of the image border.
BoxMask border_mask(const Box& measured, const Intrinsics& K, double margin_px);

/// Masks the sides of `measured` that lie within the box `occluder` (of an
/// object wholly in front of it), or less than margin_px outside its edge,
/// where `occluder` spans at least half of the side; returns how many it
/// masked. A detector boxes the visible part of an object, so such a side is
/// where the occluder hides it, not the object's outline: a refrigerator
/// behind a table ends at (or, seen obliquely, below) the table's top edge.
/// The caller decides which object is wholly in front (a cup standing on a
/// table is not behind it).
/// Sides: 0 left (x = b0), 1 top (y = b1), 2 right (x = b2), 3 bottom (y = b3).
int occluded_sides(const Box& measured, const Box& occluder, double margin_px, BoxMask* mask);

/// Predicted box with truncation; Jacobians optional (nullptr = not computed).
/// d_box_d_pose: right perturbation (rho, phi) of T_w_c; d_box_d_q: (dtheta, dt, ds).
/// Errors: see check_projectable; kNotEllipse (numerically not an ellipse);
/// kOutsideImage (ellipse ∩ image empty). On error outputs are untouched.
Status predict_box(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                   Eigen::Matrix<double, 4, 6>* d_box_d_pose = nullptr,
                   Eigen::Matrix<double, 4, 9>* d_box_d_q = nullptr);

/// predict_box for inputs the caller has checked as check_projectable_validated
/// requires (conic.hpp): the same result.
Status predict_box_validated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                             Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q);

/// Tangent box of the projected ellipse without image truncation (it may
/// extend beyond the image; kOutsideImage is not reported).
Status predict_box_untruncated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                               Eigen::Matrix<double, 4, 6>* d_box_d_pose = nullptr,
                               Eigen::Matrix<double, 4, 9>* d_box_d_q = nullptr);

/// Truncated box of an image ellipse (the 2-D core of predict_box):
/// bounding box of (ellipse ∩ [0,width]x[0,height]); kOutsideImage if empty.
Status truncated_ellipse_box(const Ellipse2& e, int width, int height, Box* box);

/// 2-D box helpers. A box is valid when finite with xmax > xmin, ymax > ymin.
bool box_valid(const Box& b);
double box_area(const Box& b);  ///< 0 for invalid
/// k times the box's half diagonal back-projected at depth z (ρ_box, the
/// object's apparent size there): the σ scale of the depth observations
/// (centroid_obs.hpp, depth_obs.hpp).
double scaled_box_radius(const Box& b, double z, const Intrinsics& K, double k);
/// 2-D IoU, 0 for empty/invalid boxes.
double box_iou(const Box& a, const Box& b);

}  // namespace objslam
