#pragma once
// The core solver: Gauss-Newton with Levenberg-Marquardt damping over camera
// poses (6-dof, right perturbation) and quadric landmarks (9-dof), replacing
// the paper's iSAM2 back-end. Factors (paper Eq. (1)-(3)): odometry, box, and
// the size / orientation / centroid priors, plus the solver's own gauge prior,
// weak default landmark priors and marginal priors.
//
// Linear algebra (docs/SOLVER.md): normal equations are built block-wise; the
// 9x9 landmark blocks are eliminated by Schur complement, the reduced pose
// system (<= 6*kWindowKeyframes online, <= 6*kBatchKeyframes batch) is
// factorised by a dense in-place Cholesky on a buffer allocated once in init(),
// and the landmark steps are recovered by back-substitution. A step raising
// the cost (or producing a non-finite / invalid state) is rejected and the
// damping raised; a failed factorisation also raises the damping.
//
// Modes:
//  * kOnline (default): a sliding window of SolverParams::window_keyframes
//    keyframes. When a keyframe leaves the window its factors are linearised
//    and the keyframe is marginalised; the result is kept as a Gaussian prior
//    on the new oldest pose and one prior per landmark the keyframe saw
//    (block-diagonal approximation of the marginal: pose/landmark cross terms
//    are dropped). Work per keyframe is bounded by the window, not by the
//    sequence length. Landmarks with no observation in the window are frozen.
//  * kBatch: all keyframes (<= kBatchKeyframes) in one problem.
//
// Memory: every buffer is allocated in init() (sized by the mode); nothing is
// allocated afterwards. Capacities (capacity.hpp): kMaxLandmarks landmarks,
// kMaxObsPerKeyframe observations per keyframe, one observation per
// (landmark, keyframe). Exceeding one is reported (status + counter).
//
// Determinism: no clock (unless the caller sets a time budget), fixed
// iteration order everywhere, so the same call sequence gives bit-identical
// results.
//
// Thread-safety: none; one thread owns a Solver.
#include <array>
#include <cstdint>

#include "objslam/core/capacity.hpp"
#include "objslam/core/factors/factors.hpp"
#include "objslam/core/geometry/box.hpp"
#include "objslam/core/geometry/quadric.hpp"
#include "objslam/core/solver/solver_params.hpp"
#include "objslam/core/static_vector.hpp"
#include "objslam/core/status.hpp"

namespace objslam {

/// The LLM priors of one landmark (paper Eq. (3)). A disabled block gets the
/// solver's weak default prior around the landmark's initial value instead.
struct LandmarkPriors {
  bool use_size = false, use_orientation = false, use_centroid = false;
  Vec3 s_hat_sorted = Vec3::Ones();   ///< ascending, see size_prior_target
  /// Gravity-aligned size prior (size_prior_target_up): axis 2 against the
  /// height, entry 2 of s_hat_sorted / size_sigma.
  bool size_up_axis = false;
  Vec3 size_sigma = Vec3::Ones();
  /// The class prior's semi-axes in the layout of s_hat_sorted (SizePriorTarget::s_alpha):
  /// the reference of the size floor (SolverParams::size_floor_ratio). Zero: none given,
  /// the floor refers to s_hat_sorted.
  Vec3 s_class = Vec3::Zero();
  Mat3 R_alpha = Mat3::Identity();    ///< see orientation_prior_target
  Vec3 rot_sigma = Vec3::Ones();
  Vec3 t_alpha = Vec3::Zero();
  Vec3 centroid_sigma = Vec3::Ones();
  /// Never mature while set (its boxes refine it with the poses held): a landmark started
  /// from boxes cut by the image border, whose estimate is the visible part's (System).
  bool hold_poses = false;
};

struct SolveReport {
  Status status = Status::kOk;  ///< kOk, kNotFound (nothing to solve), kIllConditioned (no step could be factorised)
  bool converged = false;       ///< stopped on relative_cost_tol / step_tol
  bool stalled = false;          ///< stopped after a rejected step that promised < stall_factor * relative_cost_tol
  bool predicted_stop = false;  ///< converged because the next step's predicted decrease was below relative_cost_tol
  bool time_budget_hit = false;
  int iterations = 0;           ///< linear solves
  int accepted_steps = 0;
  int rejected_steps = 0;       ///< cost increase or invalid state
  int failed_factorizations = 0;
  double initial_cost = 0;      ///< objective at entry (sum over valid terms)
  double final_cost = 0;
  double final_lambda = 0;
  int poses = 0, landmarks = 0, observations = 0;  ///< active in this solve
  int dropped_terms = 0;        ///< box/prior terms with non-kOk status at the final state
  int immature_landmarks = 0;   ///< active landmarks not yet acting on poses (SolverParams maturity)
  int pose_gated_observations = 0;  ///< box terms kept off the poses by the chi^2 gate (last linearisation)
  /// Costs after each accepted step (first = initial_cost).
  StaticVector<double, cap::kMaxCostHistory> cost_history;
  /// Landmarks whose information is (near) singular; more are only counted.
  StaticVector<std::uint32_t, cap::kMaxReportedIds> ill_conditioned;
  int ill_conditioned_total = 0;
};

struct SolverCounters {
  std::uint64_t keyframes_added = 0;
  std::uint64_t keyframes_refused = 0;        ///< batch full / invalid input
  std::uint64_t keyframes_marginalized = 0;
  std::uint64_t landmarks_added = 0;
  std::uint64_t landmarks_refused = 0;
  std::uint64_t landmarks_pruned = 0;
  std::uint64_t observations_added = 0;
  std::uint64_t observations_refused = 0;     ///< capacity, unknown keyframe/landmark, duplicate, bad box
  std::uint64_t solves = 0;
  std::uint64_t rejected_steps = 0;
  std::uint64_t failed_factorizations = 0;
};

// Read-only views of the current problem (for tests, benchmarks, exporters).
struct KeyframeView {
  std::int64_t id = -1, t_ns = 0;
  Pose T;                                  ///< current estimate T_w_c
  bool has_odom = false;                   ///< odometry factor from the previous window keyframe
  Pose odom;                               ///< u_prev_cur
  Mat6 odom_sqrt_info = Mat6::Zero();
  bool has_prior = false;                  ///< gauge or marginal prior: r = A local(ref, T) + b
  Pose prior_ref;
  Mat6 prior_A = Mat6::Zero();
  Vec6 prior_b = Vec6::Zero();
  int num_obs = 0;
};
struct ObservationView {
  std::uint32_t landmark = 0;
  Box box = Box::Zero();
  BoxMask mask;
  double weight = 1.0;  ///< correlation weight (SolverParams::box_corr_angle_deg)
  bool has_centroid = false;      ///< with a depth centroid observation (add_observation)
  Vec3 centroid_c = Vec3::Zero();
  double centroid_sigma = 0.0;
  bool has_depth = false;  ///< with a surface depth observation (add_observation)
  DepthMeasurement depth;
};
struct LandmarkView {
  std::uint32_t id = 0;
  Quadric q;            ///< current estimate
  Quadric initial;      ///< reference of the weak default priors
  LandmarkPriors priors;
  bool has_marginal = false;  ///< marginal prior: r = A local9(ref, q) + b
  Quadric marginal_ref;
  Mat9 marginal_A = Mat9::Zero();
  Vec9 marginal_b = Vec9::Zero();
  int window_obs = 0;
  int fixed_obs = 0;          ///< box factors kept at the fixed poses of keyframes that left the window
  bool mature = false;        ///< acts on poses (SolverParams::mature_*)
  double parallax_deg = 0;    ///< largest ray angle at the centroid between its observing cameras
};

/// Quadric chart used by the linear priors: (Log(R0^T R), t - t0, s - s0).
Vec9 quadric_local(const Quadric& q0, const Quadric& q);
/// Linear prior r = A local(ref, T) + b and its Jacobian (right perturbation).
void eval_pose_linear_prior(const Pose& T, const Pose& ref, const Mat6& A, const Vec6& b, Vec6* r, Mat6* J);
void eval_quadric_linear_prior(const Quadric& q, const Quadric& ref, const Mat9& A, const Vec9& b, Vec9* r, Mat9* J);
/// Weak default prior of the blocks disabled in `pr` (rows of enabled blocks are 0).
void eval_weak_prior(const Quadric& q, const Quadric& initial, const LandmarkPriors& pr, const SolverParams& sp,
                     Vec9* r, Mat9* J);

class Solver {
 public:
  enum class Mode : std::uint8_t { kOnline, kBatch };

  Solver();
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Allocates every buffer (the only allocation of the solver's life) and
  /// resets the problem. kInvalidInput for bad parameters/intrinsics,
  /// kCapacityExceeded if memory could not be obtained. May be called again
  /// (re-allocates; not on a real-time path).
  Status init(Mode mode, const SolverParams& sp, const FactorParams& fp, const Intrinsics& K);
  /// Clears the problem, keeping the buffers (no allocation).
  void reset();

  /// Adds a keyframe. For the first one `odom_prev_cur` is ignored and a gauge
  /// prior is used; later ones get the odometry factor from the previous
  /// keyframe. Online: a full window first marginalises its oldest keyframe.
  /// Returns the keyframe id (0, 1, 2, ...) or -1 (refused, counted).
  std::int64_t add_keyframe(std::int64_t t_ns, const Pose& T_w_c_initial, const Pose& odom_prev_cur,
                            const Mat6& odom_sqrt_info);
  /// kInvalidInput (duplicate id, invalid quadric), kCapacityExceeded (full and
  /// pruning disabled or impossible).
  Status add_landmark(std::uint32_t id, const Quadric& initial, const LandmarkPriors& priors);
  /// kNotFound (keyframe not in the window / unknown landmark), kInvalidInput
  /// (non-finite or empty box, duplicate landmark in the keyframe),
  /// kCapacityExceeded (kMaxObsPerKeyframe). Refusals are counted.
  /// centroid_c: the box's depth centroid in the camera frame (m) with its
  /// sigma (m), a centroid observation factor with the box
  /// (factors/centroid_obs.hpp); nullptr: the box alone. depth: the surface
  /// depth on the box centre's ray (factors/depth_obs.hpp; ray.z() > 0,
  /// z > 0, sigma > 0), a depth term with the box; nullptr: none.
  Status add_observation(std::int64_t keyframe, std::uint32_t landmark, const Box& measured, const BoxMask& mask,
                         const Vec3* centroid_c = nullptr, double centroid_sigma = 0.0,
                         const DepthMeasurement* depth = nullptr);
  /// Removes the landmark and its observations. kNotFound if unknown.
  Status remove_landmark(std::uint32_t id);

  /// Runs LM on the window (online) or all keyframes (batch).
  SolveReport optimize();

  bool pose(std::int64_t keyframe, Pose* out) const;
  /// The landmark's quadric; with `constrained`, also landmark_constrained(),
  /// and with `held`, whether it was added with LandmarkPriors::hold_poses,
  /// from the same lookup (the slots are scanned once).
  bool landmark(std::uint32_t id, Quadric* out, bool* constrained = nullptr, bool* held = nullptr) const;
  /// Whether the landmark acts on poses yet (false also for an unknown id).
  bool landmark_mature(std::uint32_t id) const;
  /// Whether the landmark's own estimate is determined by its views: depth (a
  /// centroid prior or a depth observation) or a parallax of at least
  /// SolverParams::mature_min_parallax_deg, and not reported ill-conditioned at
  /// the start of the last solve it was in (ill_conditioned_ratio). A landmark
  /// without is never mature, so it stays out of the pose solve. False for an
  /// unknown id.
  bool landmark_constrained(std::uint32_t id) const;
  /// The correlation weight (SolverParams::box_corr_angle_deg) of the box of
  /// `landmark` in `keyframe`; false when that keyframe is not in the window or
  /// holds no box of it.
  bool observation_weight(std::int64_t keyframe, std::uint32_t landmark, double* w) const;
  /// The box-error correlation at no change of view in use
  /// (SolverParams::box_corr_rho0, or its online estimate).
  double box_correlation() const;
  Pose latest_pose() const;
  std::int64_t latest_keyframe() const { return next_kf_id_ - 1; }
  const SolverCounters& counters() const { return counters_; }
  int num_landmarks() const;
  Mode mode() const { return mode_; }
  bool initialized() const { return initialized_; }
  /// Bytes allocated by init() (besides sizeof(Solver)).
  std::size_t allocated_bytes() const { return allocated_bytes_; }

  // --- views ------------------------------------------------------------------
  int window_size() const { return n_kf_; }
  bool window_keyframe(int k, KeyframeView* out) const;  ///< k = 0 oldest
  bool window_observation(int k, int j, ObservationView* out) const;
  static constexpr int landmark_slots() { return static_cast<int>(cap::kMaxLandmarks); }
  bool landmark_view(int slot, LandmarkView* out) const;  ///< false for an empty slot
  /// Objective (same terms and conventions as optimize()) with the window
  /// poses replaced by `poses[k]` and landmark slot i by `quadrics[i]`
  /// (nullptr: current values). Terms whose evaluation fails are skipped.
  double window_cost(const Pose* poses, const Quadric* quadrics) const;

  const SolverParams& params() const { return sp_; }
  const FactorParams& factor_params() const { return fp_; }
  const Intrinsics& intrinsics() const { return K_; }

  struct Impl;  // storage, defined in solver.cpp

 private:
  int kf_slot(int k) const;  ///< window position -> storage slot
  int find_landmark(std::uint32_t id) const;
  void marginalize_oldest();
  bool prune_one();
  void build_active();
  double linearize(int buf, bool trial);
  double delta_cost(int buf_new, int buf_old) const;
  bool solve_step(double lambda, double* predicted_decrease);
  double stale_decrement() const;
  void marginal_box_terms(int s0, Mat6* H00, Vec6* g0, std::array<bool, cap::kMaxObsPerKeyframe>* ok);
  void begin_solve(SolveReport* rep);
  void report_ill_conditioned(SolveReport* rep);
  bool form_trial(double* max_step);
  void accept_trial(int bt);
  void report_final_state(SolveReport* rep) const;
  void update_correlation();

  Mode mode_ = Mode::kOnline;
  SolverParams sp_;
  FactorParams fp_;
  Intrinsics K_;
  bool initialized_ = false;
  int kf_cap_ = 0;          ///< keyframe slots (window or batch)
  int n_kf_ = 0;            ///< keyframes in the window
  int head_ = 0;            ///< slot of the oldest window keyframe
  std::int64_t next_kf_id_ = 0;
  SolverCounters counters_;
  // Running sums of the box-residual correlation estimate (update_correlation).
  double corr_num_ = 0, corr_den_ = 0;
  std::size_t allocated_bytes_ = 0;
  Impl* impl_ = nullptr;
};

}  // namespace objslam
