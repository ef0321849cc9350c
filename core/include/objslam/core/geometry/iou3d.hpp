#pragma once
// Exact IoU of two oriented 3-D boxes (pose world <- box, half-extents).
// Intersection volume: box B's polyhedron is clipped by the six half-spaces
// of box A (Sutherland-Hodgman on every face, the cut closed by a cap face),
// then the volume of the convex result follows from the divergence theorem.
// Fixed-size storage, no heap. A quadric is compared as the box with the same
// pose and half-extents s.
#include "objslam/core/geometry/quadric.hpp"

namespace objslam {

/// Volume of the intersection of two oriented boxes (0 for invalid input).
double intersection_volume3d(const Pose& A, const Vec3& half_A, const Pose& B, const Vec3& half_B);
/// Exact oriented-box IoU in [0, 1]; 0 for invalid input (non-finite, half <= 0).
double iou3d(const Pose& A, const Vec3& half_A, const Pose& B, const Vec3& half_B);
/// IoU of the boxes circumscribing two quadrics (pose, half-extents s).
inline double iou3d(const Quadric& a, const Quadric& b) { return iou3d(a.pose(), a.s, b.pose(), b.s); }

}  // namespace objslam
