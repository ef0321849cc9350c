#pragma once
// Evaluation of a priors table against labelled boxes (paper §IV-C):
//  - MRE: mean over objects of mean_k |p_k - g_k| / g_k, with the prior's
//    (length, width, height) and the box extents each sorted ascending (the
//    assignment of dimensions to axes is not compared);
//  - MRE per category (label);
//  - share of objects whose labelled volume dx*dy*dz exceeds the prior's
//    length*width*height;
//  - orientation accuracy, strict (codes equal) and weighted (equal: 1;
//    different but either side 2 = uncertain: 0.5; else 0).
// Ground-truth orientation class of a box (world z up):
//  - the box axis most aligned with world up must be within kTiltDeg of it,
//    else the box is tilted: 2 (uncertain);
//  - h = extent along that axis, m = the larger horizontal extent:
//    0 (vertical) if h >= kExtentRatio * m, 1 (horizontal) if
//    m >= kExtentRatio * h, else 2 (extents close: uncertain).
// Objects whose label has no prior (PriorsTable::find, tolerant) are skipped
// with a warning naming their line.
#include <map>
#include <string>
#include <vector>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/objects.hpp"

namespace objslam::sim {

inline constexpr double kExtentRatio = 1.2;
inline constexpr double kTiltDeg = 15.0;

/// 0 vertical, 1 horizontal, 2 uncertain (see above).
int gt_orientation_class(const ObjectRow& o);

struct CategoryEval {
  std::size_t n = 0;
  double mre = 0;
};

struct PriorsEval {
  std::size_t objects = 0;    ///< objects with a prior (evaluated)
  std::size_t unmatched = 0;  ///< objects without a prior (skipped)
  double mre = 0;
  double volume_exceed_share = 0;
  double orientation_strict = 0;
  double orientation_weighted = 0;
  std::map<std::string, CategoryEval> per_category;  ///< by GT label
};

/// False (and an error) when no object could be evaluated.
bool evaluate_priors(const PriorsTable& priors, const std::vector<ObjectRow>& gt, const std::string& gt_file,
                     PriorsEval& out, Diagnostics& diag);

/// The result as JSON text (stable key order, %.6f-like precision).
std::string priors_eval_json(const PriorsEval& e);

}  // namespace objslam::sim
