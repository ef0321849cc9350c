#pragma once
// Parameters of the front end (short-term tracking, long-term association,
// landmark initialisation and life cycle, gravity). Every value has a
// documented default and a sensible range; objslam::Params aggregates this
// struct (core/include/objslam/core/params.hpp). Units are in the names or
// the comments: px = pixels, m = metres, frames = processed frames.
#include <cstdint>

namespace objslam {

struct FrontendParams {
  // ---- detections ----------------------------------------------------------
  /// Detections scoring below this are ignored. Range [0, 1].
  double min_score = 0.3;
  /// Boxes smaller than this (either side) are ignored. Range [1, 50] px.
  double min_box_side_px = 4.0;
  /// Per-class score thresholds overriding min_score: "label:score" entries separated by ';'
  /// (e.g. "person:0.6;dining table:0.5"), a static string owned by the caller. nullptr or "" =
  /// min_score for every class (the default: no class is singled out). Scores in [0, 1].
  const char* class_min_score = nullptr;

  // ---- SORT short-term tracker (Bewley et al. 2016) -------------------------
  /// Minimum IoU(predicted track box, detection) for a track-detection match. Range [0.1, 0.7].
  double sort_iou_gate = 0.3;
  /// A track not updated for more than this many frames dies. Range [1, 30].
  int sort_max_age = 5;
  /// Hits (matched frames, including its birth) before a track may create a landmark. Range [1, 10].
  int sort_min_hits = 2;
  /// ... the same for a detection whose depth gives its centroid in a sparse sequence (frames at
  /// least depth_init_sparse_gap_s apart, and the first frame): one good view plus the size prior initialises, since at
  /// 1 Hz a SORT track rarely survives to a second hit; the evidence rule (confirm_min_obs_depth)
  /// still needs a second observation before the landmark is confirmed. Measured: 3rscan-like
  /// (12 frames, seeds 1-3, full association) recall 0.32/0.17/0.22 -> 0.68/0.63/0.70 (0.60/0.54/0.70 without the first frame); applied to
  /// dense 30 Hz video it cost fr3-like its couch (a single-view start), hence only sparse. Range [1, 10].
  int depth_init_min_hits = 1;
  /// Frames at least this far apart count as sparse (SORT's constant-velocity IoU tracking links
  /// boxes of consecutive video frames, 0.03-0.1 s apart, not views a second apart). Range [0.1, 2] s.
  double depth_init_sparse_gap_s = 0.25;
  /// Kalman filter noise (state cx, cy, w, h and their velocities in px/frame).
  double kf_init_pos_sigma_px = 10.0;   ///< initial std. dev. of cx, cy, w, h. Range [1, 50].
  double kf_init_vel_sigma_px = 20.0;   ///< initial std. dev. of the velocities. Range [1, 100].
  double kf_q_pos_px = 2.0;             ///< process noise std. dev. per frame, positions. Range [0.1, 20].
  double kf_q_vel_px = 2.0;             ///< process noise std. dev. per frame, velocities. Range [0.1, 20].
  double kf_r_px = 4.0;                 ///< measurement noise std. dev. of cx, cy, w, h. Range [0.5, 20].

  // ---- long-term association, paper Eq. (4)-(5) -----------------------------
  // w = IoU(b, beta(x, q)) + w_s * psi + w_d / max(||t_j - t_hat||, assoc_dist_floor_m)
  /// w_s, weight of the semantic term psi in {0, 1}. Range [0, 2].
  double assoc_w_semantic = 0.5;
  /// w_d, weight of the inverse centroid distance (only with depth). Range [0, 1] m.
  double assoc_w_distance = 0.1;
  /// Distances below this count as this (bounds the inverse-distance term by w_d / floor). Range [0.01, 0.5] m.
  double assoc_dist_floor_m = 0.1;
  /// s_th: GloVe Euclidean distance at or below which two labels are "similar" (psi = 1), see
  /// embeddings.hpp (kDefaultLabelSimilarity). Range [4, 7].
  double assoc_semantic_threshold = 5.5;
  /// Gate: a match needs at least this IoU with the predicted box ... Range [0, 0.5].
  double assoc_min_iou = 0.1;
  /// ... or, with depth, a centroid distance below this. Range [0.1, 2] m.
  double assoc_max_dist_m = 0.5;
  /// Gate: a match needs at least this total weight. Range [0.1, 2].
  double assoc_min_weight = 0.6;
  /// Require psi = 1 (similar labels) for any match. true / false. Default false, as in the
  /// paper's Eq. (4) where psi only adds weight: a detector's label confusion (cup/bottle, mouse/
  /// cell phone) then matches the landmark that is there instead of creating a duplicate, and the
  /// landmark's label is the majority of its observations' labels (landmarks.hpp). Measured on the
  /// synthetic office scene (seed 1): FP 9 -> 0 at equal TP.
  bool assoc_require_similar_label = false;
  /// Bonus added to the weight of a track's current landmark, so the LSAP must disagree by more
  /// than this to move a track to another landmark. Range [0, 2].
  double assoc_track_bonus = 0.5;
  /// Oracle association: a detection's Detection::instance (>= 0) maps straight to a landmark.
  bool oracle_association = false;

  // ---- initialisation --------------------------------------------------------
  /// Boxes within this many pixels of the image border are not used to initialise. Range [0, 50] px.
  double border_margin_px = 8.0;
  /// ... except after a sparse gap (depth_init_sparse_gap_s; not the first frame) with depth,
  /// from the depth of the visible part: on short arcs a large object may be cut by the border
  /// in every view.
  bool border_init_sparse_depth = true;
  /// ... and in video with depth, once a track has been cut by the border for this many hits
  /// (0 = never): an object that stays at the image edge is never seen whole, and waiting longer
  /// loses it (fr1-like: a chair seen in 17 frames, all cut). Range [0, 1000].
  int border_init_min_hits = 0;
  /// Depth samples taken inside a box (grid subsampling); at most kMaxDepthSamples (4096). Range [64, 4096].
  int depth_max_samples = 1024;
  /// Fewer valid depth samples than this: no depth initialisation. Range [4, 256].
  int depth_min_samples = 16;
  /// Interquartile-range filter: keep [Q1 - k IQR, Q3 + k IQR]. Range [0.5, 3].
  double depth_iqr_k = 1.5;
  /// Depth values outside [min, max] are treated as invalid. Ranges [0.05, 1] m and [2, 20] m.
  double depth_min_m = 0.1;
  double depth_max_m = 10.0;
  /// Depth sees the front surface: place the centroid behind it by the
  /// expected depth semi-axis (init.hpp). false: the surface mean (former).
  bool depth_centroid_behind_surface = true;
  /// Smallest initial semi-axis. Range [0.005, 0.1] m.
  double min_semi_axis_m = 0.02;
  /// Size assumed (full extent, each axis) for a class without a prior and without depth. Range [0.1, 1] m.
  double default_object_size_m = 0.4;
  /// Two views of a track triangulate the box centre only with at least this baseline ... Range [0.02, 1] m.
  double tri_min_baseline_m = 0.1;
  /// ... and this angle between the two rays. Range [1, 20] degrees.
  double tri_min_angle_deg = 3.0;

  // ---- landmark life cycle: evidence before confirmation (docs/FRONTEND.md) --
  /// Observations (frames it was matched in) before a landmark whose depth supported at least
  /// confirm_min_depth_views of them is confirmed: depth measures the centroid in one view, so two
  /// consistent views confirm (sparse RGB-D: objects seen in 2-3 frames must survive). Range [1, 10].
  int confirm_min_obs_depth = 2;
  /// Depth-supported observations needed for the depth rule above. Range [1, 10].
  int confirm_min_depth_views = 1;
  /// Observations before a landmark without depth support is confirmed: a box gives a ray, not a
  /// point, so a monocular landmark needs more views, and a class the detector reports in fewer
  /// frames than this never becomes a landmark (at 30 Hz: a third of a second of steady
  /// detection). Range [3, 60].
  int confirm_min_obs_mono = 10;
  /// Monocular: the largest angle between two of a landmark's box-centre rays whose camera centres
  /// are at least tri_min_baseline_m apart must reach this (the rays triangulate the centroid; a
  /// landmark placed only by the size prior along one ray never qualifies). At 1 px of box-centre
  /// noise and f = 520 px the depth error is about (0.11 deg / angle) of the depth. Range [2, 30] degrees.
  double confirm_min_parallax_deg = 5.0;
  /// The map's centroid must lie at least depth_min_m in front of every recorded view (else the
  /// unconfirmed landmark is pruned), and the ray to it must fall within the view's box: angle to
  /// the box-centre ray at most the box's angular radius (half its diagonal) plus this. Range [0, 10] degrees.
  double confirm_ray_tolerance_deg = 2.0;
  /// ... and no farther than this from the nearest camera that saw it: the useful range of an
  /// indoor detector / depth camera (TUM's Kinect: 0.5-5 m usable depth, detections of objects
  /// beyond ~8 m are a few pixels). Range [3, 30] m.
  double confirm_max_range_m = 8.0;
  /// Views recorded per landmark: a new view is kept when its ray turns by at least this from the
  /// last recorded one, or its camera moved tri_min_baseline_m (the first view always stays). Range [0.5, 10] degrees.
  double view_min_separation_deg = 2.0;
  /// An unconfirmed landmark unseen for more than this many frames is pruned. Range [5, 300].
  int prune_unconfirmed_after_frames = 30;
  /// Two landmarks that were never matched in the same frame are merge candidates when their
  /// labels are similar (psi) or confusable (merge_confusable_labels), their extents overlap: the
  /// centroids are closer than this fraction of the smaller one's mean semi-axis, or one centroid is
  /// inside the other's ellipsoid, or their 3-D IoU is at least merge_min_iou3d ... Range [0.2, 1.5].
  double merge_dist_ratio = 0.6;
  /// Two detections of one frame make their landmarks co-visible (never merged) unless their boxes
  /// cover one image region: intersection / smaller box area at least this. A detector's double
  /// detection of one object (fr2_desk YOLOv5: cell phone + cell phone in 50 frames, bottle + cup in
  /// 118, cup + vase in 81 at box IoU > 0.3) must not make its two landmarks "two objects"; two
  /// objects side by side overlap less (same-class pairs of a frame: 90 % at IoU < 0.05). Range [0.3, 1].
  double covis_max_box_overlap = 0.5;
  /// ... (3-D IoU of the boxes circumscribing the two ellipsoids; 0 disables). Range [0, 0.8].
  double merge_min_iou3d = 0.2;
  /// Groups of labels a COCO detector confuses for one physical object (GloVe puts them farther
  /// apart than assoc_semantic_threshold: cup-bowl 8.9, tv-laptop 8.4, mouse-remote 8.4): groups
  /// separated by ';', labels by ','. Only merges use it (co-visible landmarks are never merged).
  /// nullptr or "" = none.
  const char* merge_confusable_labels =
      "cup,bowl,wine glass,vase,bottle;tv,laptop;mouse,remote,cell phone;couch,chair,bench;book,laptop";
  /// ... their mean semi-axes differ by less than this factor ... Range [1.2, 4].
  double merge_size_ratio = 2.0;
  /// ... and both have been candidates for this many consecutive frames ("converged together"). Range [1, 30].
  int merge_consistent_frames = 3;
  /// The extents of a confirmed landmark its views do not determine (MapLandmark::constrained
  /// false: monocular, too little parallax) also overlap a determined one's when that one's
  /// centroid lies inside the box of every view it recorded: its range along those rays is a
  /// guess, so a same-label landmark never seen with it, on those rays, is the same object; the
  /// determined one is kept. Off: on fr2_desk it merges the fragments (34 -> 31 landmarks; with
  /// drifting odometry 36 -> 29.4, ATE 0.055 -> 0.053 m) but moves the ground-truth-odometry ATE
  /// 0.0093 -> 0.0103 m (issue 12's target: 0.01), and without priors 0.001 -> 0.007 m
  /// (docs/FRONTEND.md, "Merging along the rays").
  bool merge_along_rays = false;

  // ---- gravity ----------------------------------------------------------------
  /// RANSAC floor-plane fit: iterations, back-projected points, inlier distance, seed.
  int gravity_ransac_iterations = 200;   ///< Range [20, 2000].
  int gravity_max_points = 2048;         ///< at most kMaxGravityPoints (2048). Range [100, 2048].
  double gravity_inlier_m = 0.02;        ///< Range [0.005, 0.1] m.
  double gravity_min_inlier_fraction = 0.15;  ///< of the points, for a plane to count. Range [0.05, 0.5].
  double gravity_max_angle_deg = 35.0;   ///< floor normal vs camera -y. Range [10, 60] degrees.
  std::uint64_t gravity_seed = 12345;
  /// Successful floor fits averaged before the front end stops fitting (without accelerometer). Range [1, 50].
  int gravity_floor_fits = 5;
  /// Used when neither accelerometer nor a floor plane gives gravity: "up" in the world frame.
  double user_up_w[3] = {0.0, 0.0, 1.0};
};

}  // namespace objslam
