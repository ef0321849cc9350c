// Named access to the numeric parameters of objslam::Params (params.hpp):
// one table, so that a run option or a robot's configuration file sets any of
// them by the name of its field without code of its own.
#include <cmath>
#include <cstring>

#include "objslam/core/params.hpp"

namespace objslam {

namespace {

enum class Kind : unsigned char { kDouble, kInt, kBool };

struct Entry {
  const char* name;
  Kind kind;
  std::size_t offset;  ///< byte offset in Params
};

#define OBJSLAM_P(part, field, kind) \
  Entry { #part "." #field, kind, offsetof(Params, part) + offsetof(decltype(Params::part), field) }

const Entry kEntries[] = {
    OBJSLAM_P(factor, sigma_px, Kind::kDouble),
    OBJSLAM_P(factor, sigma_rel, Kind::kDouble),
    OBJSLAM_P(factor, box_kernel_width, Kind::kDouble),
    OBJSLAM_P(factor, box_pose_gate_chi2, Kind::kDouble),
    OBJSLAM_P(factor, border_margin_px, Kind::kDouble),
    OBJSLAM_P(factor, k_s, Kind::kDouble),
    OBJSLAM_P(factor, size_prior_up_axis, Kind::kBool),
    OBJSLAM_P(factor, k_t, Kind::kDouble),
    OBJSLAM_P(factor, k_c, Kind::kDouble),
    OBJSLAM_P(factor, k_d, Kind::kDouble),
    OBJSLAM_P(factor, depth_sigma_z2, Kind::kDouble),
    OBJSLAM_P(factor, depth_obs_boxes, Kind::kBool),
    OBJSLAM_P(factor, depth_gate_sigma, Kind::kDouble),
    OBJSLAM_P(factor, depth_obs_sized, Kind::kBool),
    OBJSLAM_P(factor, k_x, Kind::kDouble),
    OBJSLAM_P(factor, k_y, Kind::kDouble),
    OBJSLAM_P(factor, k_z, Kind::kDouble),
    OBJSLAM_P(solver, max_iterations_online, Kind::kInt),
    OBJSLAM_P(solver, max_iterations_batch, Kind::kInt),
    OBJSLAM_P(solver, window_keyframes, Kind::kInt),
    OBJSLAM_P(solver, marginalize, Kind::kBool),
    OBJSLAM_P(solver, fixed_observations, Kind::kInt),
    OBJSLAM_P(solver, frozen_settle_iterations, Kind::kInt),
    OBJSLAM_P(solver, size_floor_ratio, Kind::kDouble),
    OBJSLAM_P(solver, mature_min_observations, Kind::kInt),
    OBJSLAM_P(solver, mature_min_parallax_deg, Kind::kDouble),
    OBJSLAM_P(solver, box_after_maturity, Kind::kBool),
    OBJSLAM_P(solver, objects_act_on_poses, Kind::kBool),
    OBJSLAM_P(solver, box_corr_angle_deg, Kind::kDouble),
    OBJSLAM_P(solver, box_corr_rho0, Kind::kDouble),
    OBJSLAM_P(solver, box_corr_estimate, Kind::kBool),
    OBJSLAM_P(solver, box_corr_prior_pairs, Kind::kDouble),
    OBJSLAM_P(frontend, min_score, Kind::kDouble),
    OBJSLAM_P(frontend, min_box_side_px, Kind::kDouble),
    OBJSLAM_P(frontend, sort_iou_gate, Kind::kDouble),
    OBJSLAM_P(frontend, sort_max_age, Kind::kInt),
    OBJSLAM_P(frontend, sort_min_hits, Kind::kInt),
    OBJSLAM_P(frontend, assoc_w_semantic, Kind::kDouble),
    OBJSLAM_P(frontend, assoc_w_distance, Kind::kDouble),
    OBJSLAM_P(frontend, assoc_min_iou, Kind::kDouble),
    OBJSLAM_P(frontend, assoc_max_dist_m, Kind::kDouble),
    OBJSLAM_P(frontend, assoc_min_weight, Kind::kDouble),
    OBJSLAM_P(frontend, depth_centroid_behind_surface, Kind::kBool),
    OBJSLAM_P(frontend, tri_min_baseline_m, Kind::kDouble),
    OBJSLAM_P(frontend, tri_min_angle_deg, Kind::kDouble),
    OBJSLAM_P(frontend, depth_init_min_hits, Kind::kInt),
    OBJSLAM_P(frontend, depth_init_sparse_gap_s, Kind::kDouble),
    OBJSLAM_P(frontend, border_init_sparse_depth, Kind::kBool),
    OBJSLAM_P(frontend, border_init_min_hits, Kind::kInt),
    OBJSLAM_P(frontend, confirm_min_obs_depth, Kind::kInt),
    OBJSLAM_P(frontend, confirm_min_depth_views, Kind::kInt),
    OBJSLAM_P(frontend, confirm_min_obs_mono, Kind::kInt),
    OBJSLAM_P(frontend, confirm_min_parallax_deg, Kind::kDouble),
    OBJSLAM_P(frontend, confirm_ray_tolerance_deg, Kind::kDouble),
    OBJSLAM_P(frontend, confirm_max_range_m, Kind::kDouble),
    OBJSLAM_P(frontend, view_min_separation_deg, Kind::kDouble),
    OBJSLAM_P(frontend, prune_unconfirmed_after_frames, Kind::kInt),
    OBJSLAM_P(frontend, merge_dist_ratio, Kind::kDouble),
    OBJSLAM_P(frontend, merge_size_ratio, Kind::kDouble),
    OBJSLAM_P(frontend, merge_min_iou3d, Kind::kDouble),
    OBJSLAM_P(frontend, covis_max_box_overlap, Kind::kDouble),
    OBJSLAM_P(frontend, merge_consistent_frames, Kind::kInt),
    OBJSLAM_P(frontend, merge_along_rays, Kind::kBool),
    OBJSLAM_P(pipeline, keyframe_min_trans_m, Kind::kDouble),
    OBJSLAM_P(pipeline, keyframe_min_rot_rad, Kind::kDouble),
    OBJSLAM_P(pipeline, keyframe_max_gap, Kind::kInt),
    OBJSLAM_P(pipeline, odom_noise_trans_per_m, Kind::kDouble),
    OBJSLAM_P(pipeline, odom_noise_rot_per_m, Kind::kDouble),
    OBJSLAM_P(pipeline, odom_noise_rot_per_rad, Kind::kDouble),
    OBJSLAM_P(pipeline, odom_noise_trans_floor, Kind::kDouble),
    OBJSLAM_P(pipeline, odom_noise_rot_floor, Kind::kDouble),
    OBJSLAM_P(pipeline, mask_occluded_sides, Kind::kBool),
    OBJSLAM_P(pipeline, box_shaped_tables, Kind::kBool),
    OBJSLAM_P(pipeline, occlusion_margin_px, Kind::kDouble),
};

#undef OBJSLAM_P

constexpr std::size_t kCount = sizeof(kEntries) / sizeof(kEntries[0]);

}  // namespace

std::size_t param_count() { return kCount; }

const char* param_name(std::size_t i) { return i < kCount ? kEntries[i].name : nullptr; }

Status set_param(Params* p, const char* key, double value) {
  if (!p || !key || !std::isfinite(value)) return Status::kInvalidInput;
  for (const Entry& e : kEntries) {
    if (std::strcmp(e.name, key) != 0) continue;
    unsigned char* base = reinterpret_cast<unsigned char*>(p) + e.offset;
    switch (e.kind) {
      case Kind::kDouble: *reinterpret_cast<double*>(base) = value; break;
      case Kind::kInt:
        if (value != std::floor(value) || std::fabs(value) > 1e9) return Status::kInvalidInput;
        *reinterpret_cast<int*>(base) = static_cast<int>(value);
        break;
      case Kind::kBool:
        if (value != 0.0 && value != 1.0) return Status::kInvalidInput;
        *reinterpret_cast<bool*>(base) = value != 0.0;
        break;
    }
    return Status::kOk;
  }
  return Status::kNotFound;
}

}  // namespace objslam
