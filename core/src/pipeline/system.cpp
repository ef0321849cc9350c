// objslam::System: front end + solver glue (see system.hpp and
// docs/PIPELINE.md). Everything is allocated in init(); the per-frame calls
// use only the fixed-size members of Impl.
#include "objslam/core/pipeline/system.hpp"

#include <cmath>
#include <Eigen/Cholesky>
#include <new>

#include "objslam/core/factors/centroid_prior.hpp"
#include "objslam/core/factors/orientation_prior.hpp"
#include "objslam/core/factors/size_prior.hpp"
#include "objslam/core/frontend/association.hpp"
#include "objslam/core/frontend/gravity.hpp"
#include "objslam/core/frontend/init.hpp"
#include "objslam/core/frontend/landmarks.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/core/frontend/sort.hpp"

namespace objslam {

namespace {
constexpr std::size_t kD = cap::kMaxDetections;
constexpr std::size_t kL = cap::kMaxLandmarks;

bool finite_box(const Box& b) { return b.allFinite() && b(2) > b(0) && b(3) > b(1); }

/// Square-root information of an odometry covariance (tangent rho, phi);
/// falls back to the default sigmas for a non-SPD or non-finite input.
Mat6 sqrt_info_of(const Mat6& cov, const FactorParams& fp, int frames) {
  const double scale = 1.0 / std::sqrt(static_cast<double>(frames < 1 ? 1 : frames));
  if (!cov.allFinite()) return odometry_sqrt_info(fp) * scale;
  Eigen::LLT<Mat6> llt(cov);
  if (llt.info() != Eigen::Success) return odometry_sqrt_info(fp) * scale;
  // cov = L L^T  ->  info = L^-T L^-1, sqrt info W = L^-1 (so W^T W = info).
  const Mat6 Linv = llt.matrixL().solve(Mat6::Identity());
  return Linv * scale;
}
}  // namespace

struct System::Impl {
  Solver solver;
  SortTracker sort;
  Associator assoc;
  LandmarkTable table;
  GravityEstimator gravity;
  DepthScratch scratch;
  const PriorsTable* priors = nullptr;

  // Per-frame scratch (fixed size).
  std::array<Box, kD> boxes{};
  std::array<Label, kD> labels{};
  std::array<bool, kD> valid{};
  std::array<std::int32_t, kD> det_track{};
  std::array<std::int32_t, kD> det_index{};  ///< filtered -> input index
  std::array<AssocDetection, kD> adets{};
  std::array<AssocResult, kD> ares{};
  std::array<std::int32_t, kD> matched_id{};  ///< landmark id per filtered detection, -1 = none
  std::array<MapLandmark, kL> map{};
  std::size_t map_count = 0;
  StaticVector<std::int32_t, cap::kMaxTracks> died;
  StaticVector<std::int32_t, kL> pruned;
  StaticVector<LandmarkMerge, kL> merges;

  // Keyframe / odometry state.
  bool started = false;
  std::uint32_t frame_index = 0;
  std::int64_t kf_id = -1;          ///< last keyframe
  Pose kf_odom;                     ///< odometry pose at the last keyframe
  Pose kf_est;                      ///< estimate of the last keyframe
  std::uint32_t kf_frame = 0;       ///< frame index of the last keyframe
  bool have_odom = false;
  Pose last_odom;
  Pose last_est;
  bool up_fixed = false;
  Vec3 up_default = Vec3(0, 0, 1);
};

// Died-track list capacity: a frame can kill at most every track.
static_assert(cap::kMaxTracks >= 1, "tracks");

System::System() = default;
System::~System() { delete impl_; }

Status System::init(const SystemConfig& cfg, const Intrinsics& K, const PriorsTable* priors) {
  if (!(K.fx > 0 && K.fy > 0 && K.width > 0 && K.height > 0) || !std::isfinite(K.cx) || !std::isfinite(K.cy))
    return Status::kInvalidInput;
  cfg_ = cfg;
  K_ = K;
  if (!impl_) impl_ = new (std::nothrow) Impl();  // the one allocation of the System (besides the solver's)
  if (!impl_) return Status::kCapacityExceeded;
  Impl& m = *impl_;
  m.sort.reset();
  m.table.clear();
  m.gravity.reset();
  m.priors = priors ? priors : &PriorsTable::builtin_coco80();
  m.started = false;
  m.frame_index = 0;
  m.kf_id = -1;
  m.map_count = 0;
  counters_ = SystemCounters{};
  cfg_.params.frontend.oracle_association = cfg.association == AssociationMode::kOracle;
  if (cfg.gravity_given) {
    const Vec3 u = cfg.gravity_up_world.normalized();
    for (int k = 0; k < 3; ++k) cfg_.params.frontend.user_up_w[k] = u(k);
  }
  const Solver::Mode mode = cfg.solve == SolveMode::kBatch ? Solver::Mode::kBatch : Solver::Mode::kOnline;
  return m.solver.init(mode, cfg_.params.solver, cfg_.params.factor, K);
}

const Solver& System::solver() const { return impl_->solver; }

std::size_t System::num_landmarks() const { return impl_ ? impl_->table.size() : 0; }

bool System::landmark(std::size_t i, LandmarkInfo* out) const {
  if (!impl_ || i >= impl_->table.size()) return false;
  const LandmarkMeta& meta = impl_->table[i];
  Quadric q;
  if (!impl_->solver.landmark(static_cast<std::uint32_t>(meta.id), &q)) return false;
  out->id = static_cast<std::uint32_t>(meta.id);
  out->label = meta.label;
  out->q = q;
  out->observations = meta.observations;
  out->confirmed = meta.confirmed;
  out->instance = meta.instance;
  return true;
}

Status System::track_and_associate(const SystemInput& in) {
  if (!impl_) return Status::kInvalidInput;
  Impl& m = *impl_;
  const FrontendParams& fp = cfg_.params.frontend;
  const FactorParams& fa = cfg_.params.factor;
  ++counters_.frames;
  last_keyframe_ = false;
  const std::uint32_t frame = m.frame_index++;

  // --- 1. pose prediction from odometry -------------------------------------
  const bool odom_ok = in.odom_valid && in.odom_T_w_c.allFinite();
  if (!odom_ok) ++counters_.odometry_lost;
  Pose T_pred;
  Pose rel_kf;  // T_kf_cur from odometry
  if (!m.started) {
    T_pred = odom_ok ? in.odom_T_w_c : Pose::Identity();
  } else if (odom_ok && m.have_odom) {
    rel_kf = m.kf_odom.inverse() * in.odom_T_w_c;
    T_pred = m.kf_est * rel_kf;
  } else {
    // Odometry lost: hold the last estimate (no motion model in the core).
    T_pred = m.last_est;
    rel_kf = m.kf_est.inverse() * T_pred;
  }
  T_pred.R = so3::normalize(T_pred.R);

  // --- 2. gravity -----------------------------------------------------------
  if (in.accel_valid && in.accel_cam.allFinite() && in.accel_cam.norm() > 1e-6) {
    m.gravity.add_accel(in.accel_cam, T_pred);
  } else if (cfg_.use_depth && in.depth.valid() && m.gravity.want_floor(fp)) {
    m.gravity.add_floor(in.depth, K_, T_pred, fp);
  }
  if (!m.started) m.up_default = T_pred.R * Vec3(0, -1, 0);  // level-camera assumption (last resort)
  GravitySource gsrc = GravitySource::kNone;
  Vec3 up = m.gravity.up(fp, &gsrc);
  if (gsrc == GravitySource::kAccelerometer) ++counters_.gravity_from_accel;
  else if (gsrc == GravitySource::kFloorPlane) ++counters_.gravity_from_floor;
  else if (cfg_.gravity_given) ++counters_.gravity_from_user;
  else up = m.up_default;
  up_w_ = up;

  // --- 3. detections: filter, SORT -------------------------------------------
  std::size_t n = 0;
  counters_.detections += in.num_detections;
  for (std::size_t i = 0; i < in.num_detections; ++i) {
    const Detection& d = in.detections[i];
    const bool ok = finite_box(d.box) && std::isfinite(d.score) && d.score >= fp.min_score &&
                    (d.box(2) - d.box(0)) >= fp.min_box_side_px && (d.box(3) - d.box(1)) >= fp.min_box_side_px &&
                    !d.label.empty();
    if (!ok || n >= kD) {
      ++counters_.detections_refused;
      continue;
    }
    m.boxes[n] = d.box;
    m.labels[n] = d.label;
    m.valid[n] = true;
    m.det_index[n] = static_cast<std::int32_t>(i);
    ++n;
  }
  m.died.clear();
  m.sort.step(m.boxes.data(), m.labels.data(), m.valid.data(), n, fp, m.det_track.data(), &m.died);
  for (std::int32_t tid : m.died) m.table.unlink_track(tid);

  // --- 4. current map from the solver ------------------------------------------
  m.map_count = 0;
  for (std::size_t i = 0; i < m.table.size(); ++i) {
    const LandmarkMeta& meta = m.table[i];
    MapLandmark& ml = m.map[m.map_count];
    if (!m.solver.landmark(static_cast<std::uint32_t>(meta.id), &ml.q)) continue;
    ml.id = meta.id;
    ml.label = meta.label;
    ++m.map_count;
  }
  const MapView view{m.map.data(), m.map_count};

  // --- 5. association -------------------------------------------------------------
  const bool depth_ok = cfg_.use_depth && in.depth.valid();
  for (std::size_t k = 0; k < n; ++k) {
    AssocDetection& a = m.adets[k];
    a = AssocDetection{};
    a.box = m.boxes[k];
    a.label = m.labels[k];
    a.valid = true;
    const int ti = m.det_track[k];
    a.track_landmark = ti >= 0 ? m.sort.tracks()[static_cast<std::size_t>(ti)].landmark_id : -1;
    if (depth_ok) {
      DepthStats ds;
      if (box_depth_stats(a.box, in.depth, fp, &m.scratch, &ds) == Status::kOk) {
        const Vec3 pc = backproject(K_, 0.5 * (a.box(0) + a.box(2)), 0.5 * (a.box(1) + a.box(3)), ds.mean);
        a.centroid_w = T_pred * pc;
        a.has_centroid = a.centroid_w.allFinite();
      }
    }
    m.matched_id[k] = -1;
  }
  if (cfg_.association == AssociationMode::kOracle) {
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t inst = in.detections[m.det_index[k]].instance;
      if (inst < 0) continue;
      for (std::size_t i = 0; i < m.table.size(); ++i)
        if (m.table[i].instance == inst) m.matched_id[k] = m.table[i].id;
    }
  } else if (n > 0) {
    m.assoc.associate(m.adets.data(), n, view, T_pred, K_, fp, m.ares.data());
    for (std::size_t k = 0; k < n; ++k)
      if (m.ares[k].map_index >= 0) m.matched_id[k] = m.map[static_cast<std::size_t>(m.ares[k].map_index)].id;
  }

  // --- 6. keyframe decision ---------------------------------------------------------
  bool want_new = false;
  for (std::size_t k = 0; k < n; ++k)
    if (m.matched_id[k] < 0) want_new = true;
  bool keyframe = false;
  if (!m.started) {
    keyframe = true;
  } else {
    const Pose d = m.kf_est.inverse() * T_pred;
    const double dt = d.t.norm();
    const double dr = so3::Log(d.R).norm();
    const std::uint32_t gap = frame - m.kf_frame;
    keyframe = dt >= cfg_.params.pipeline.keyframe_min_trans_m || dr >= cfg_.params.pipeline.keyframe_min_rot_rad ||
               gap >= static_cast<std::uint32_t>(cfg_.params.pipeline.keyframe_max_gap) ||
               (want_new && gap >= static_cast<std::uint32_t>(cfg_.params.pipeline.keyframe_min_gap));
    if (n == 0 && gap < static_cast<std::uint32_t>(cfg_.params.pipeline.keyframe_max_gap)) keyframe = false;
  }

  if (keyframe) {
    const int frames_between = m.started ? static_cast<int>(frame - m.kf_frame) : 1;
    const Pose u = m.started ? m.kf_est.inverse() * T_pred : Pose::Identity();
    const Mat6 W = sqrt_info_of(in.odom_cov, fa, frames_between);
    const std::int64_t id = m.solver.add_keyframe(in.t_ns, T_pred, u, odom_ok ? W : W * 0.1);
    if (id < 0) {
      keyframe = false;  // refused (batch full): counted by the solver
    } else {
      m.kf_id = id;
      m.kf_frame = frame;
      m.kf_est = T_pred;
      if (odom_ok) m.kf_odom = in.odom_T_w_c;
      rel_kf = Pose::Identity();
      ++counters_.keyframes;
      last_keyframe_ = true;
    }
  }
  m.started = true;
  if (odom_ok) {
    m.have_odom = true;
    m.last_odom = in.odom_T_w_c;
  }

  // --- 7. observations and new landmarks ----------------------------------------------
  for (std::size_t k = 0; k < n; ++k) {
    const Detection& d = in.detections[m.det_index[k]];
    const int ti = m.det_track[k];
    Track* tr = ti >= 0 ? &m.sort.tracks()[static_cast<std::size_t>(ti)] : nullptr;
    std::int32_t lid = m.matched_id[k];

    if (lid < 0) {
      // New-landmark candidate: only on a keyframe, from a track that has
      // lived long enough (SORT min hits), and only when it initialises.
      if (!keyframe) continue;
      const bool oracle = cfg_.association == AssociationMode::kOracle;
      if (!oracle && tr && tr->hits < fp.sort_min_hits) continue;
      const ClassPrior* cp = m.priors->find(d.label.c_str());
      const bool use_llm = cfg_.priors != PriorMode::kNone;
      InitResult init;
      Status is = Status::kNotFound;
      if (depth_ok) {
        is = init_from_depth(d.box, in.depth, K_, T_pred, up, fp, &m.scratch, &init);
      } else {
        // Monocular: triangulate the box centre from the track's first ray
        // once there is parallax, else distance from the class size prior.
        const Vec3 dir_c = backproject(K_, 0.5 * (d.box(0) + d.box(2)), 0.5 * (d.box(1) + d.box(3)), 1.0);
        const Vec3 o = T_pred.t, dir = (T_pred.R * dir_c).normalized();
        Vec3 p;
        bool tri = false;
        if (tr && tr->has_ray)
          tri = triangulate_rays(tr->ray_o, tr->ray_d, o, dir, fp.tri_min_baseline_m, fp.tri_min_angle_deg, &p);
        if (tr && !tr->has_ray) {
          tr->has_ray = true;
          tr->ray_o = o;
          tr->ray_d = dir;
        }
        is = init_from_prior(d.box, K_, T_pred, up, use_llm ? cp : nullptr, fp, &init, tri ? &p : nullptr);
      }
      if (is != Status::kOk || !init.q.valid()) {
        ++counters_.init_failed;
        continue;
      }
      // Priors of the landmark (paper Eq. (3)).
      LandmarkPriors pr;
      Quadric q0 = init.q;
      Vec3 s_alpha = sorted3(init.s_o);
      if (cp) {
        s_alpha = cp->semi_axes_sorted();
        OrientationTarget ot;
        if (orientation_prior_target(cp->orientation, q0, up, fa, &ot) == Status::kOk) {
          q0.R = ot.R_init;
          q0.s = ot.s;
          if (cfg_.priors == PriorMode::kFull || cfg_.priors == PriorMode::kOrientation) {
            pr.use_orientation = true;
            pr.R_alpha = ot.R_alpha;
            pr.rot_sigma = ot.sigma;
          }
        }
        if (cfg_.priors == PriorMode::kFull || cfg_.priors == PriorMode::kSize) {
          const SizePriorTarget st = size_prior_target(s_alpha, init.s_o, d.score, fa.k_s);
          pr.use_size = true;
          pr.s_hat_sorted = st.s_hat;
          pr.size_sigma = st.sigma;
        }
      } else {
        ++counters_.no_prior_class;
      }
      if (init.source == InitSource::kDepth && fa.use_centroid_prior) {
        // Centroid factor from depth (always on with depth: it is a
        // measurement, not an LLM prior).
        pr.use_centroid = true;
        pr.t_alpha = init.t_alpha;
        pr.centroid_sigma = centroid_prior_sigma(s_alpha, fa.k_t);
      }
      std::int32_t new_id = -1;
      if (m.table.create(d.label, frame, in.t_ns, &new_id) != Status::kOk) continue;
      if (m.solver.add_landmark(static_cast<std::uint32_t>(new_id), q0, pr) != Status::kOk) {
        m.table.remove(new_id);
        continue;
      }
      ++counters_.landmarks_created;
      if (oracle) {
        if (LandmarkMeta* meta = m.table.find(new_id)) meta->instance = d.instance;
      }
      lid = new_id;
    }

    // Observation of landmark lid.
    if (tr) {
      tr->landmark_id = lid;
      m.table.link_track(lid, tr->id);
    }
    bool just = false;
    m.table.observe(lid, frame, in.t_ns, fp, &just);
    if (just) ++counters_.landmarks_confirmed;
    if (keyframe) {
      const BoxMask mask = border_mask(d.box, K_, fa.border_margin_px);
      if (m.solver.add_observation(m.kf_id, static_cast<std::uint32_t>(lid), d.box, mask) == Status::kOk)
        ++counters_.observations;
    }
  }

  // --- 8. life cycle: prune stale unconfirmed landmarks ---------------------------------
  m.pruned.clear();
  m.table.prune(frame, fp, &m.pruned);
  for (std::int32_t id : m.pruned) {
    m.solver.remove_landmark(static_cast<std::uint32_t>(id));
    ++counters_.landmarks_pruned;
  }

  anchor_kf_ = m.kf_id;
  anchor_rel_ = rel_kf;
  current_pose_ = m.kf_est * rel_kf;
  m.last_est = current_pose_;
  return Status::kOk;
}

SolveReport System::optimise() {
  SolveReport rep;
  if (!impl_) return rep;
  Impl& m = *impl_;
  if (!last_keyframe_ || cfg_.solve == SolveMode::kBatch) return rep;
  rep = m.solver.optimize();
  counters_.ill_conditioned += static_cast<std::uint64_t>(rep.ill_conditioned_total);
  Pose T;
  if (m.solver.pose(m.kf_id, &T)) {
    m.kf_est = T;
    current_pose_ = m.kf_est * anchor_rel_;
    m.last_est = current_pose_;
  }
  // Merge duplicates that converged together (needs the updated estimates).
  m.map_count = 0;
  for (std::size_t i = 0; i < m.table.size(); ++i) {
    MapLandmark& ml = m.map[m.map_count];
    if (!m.solver.landmark(static_cast<std::uint32_t>(m.table[i].id), &ml.q)) continue;
    ml.id = m.table[i].id;
    ml.label = m.table[i].label;
    ++m.map_count;
  }
  m.merges.clear();
  m.table.merge(MapView{m.map.data(), m.map_count}, cfg_.params.frontend, &m.merges);
  for (const LandmarkMerge& g : m.merges) {
    m.solver.remove_landmark(static_cast<std::uint32_t>(g.removed));
    ++counters_.landmarks_merged;
    for (Track& tr : m.sort.tracks())
      if (tr.landmark_id == g.removed) tr.landmark_id = g.kept;
  }
  return rep;
}

SolveReport System::finish() {
  SolveReport rep;
  if (!impl_) return rep;
  Impl& m = *impl_;
  rep = m.solver.optimize();
  Pose T;
  if (m.kf_id >= 0 && m.solver.pose(m.kf_id, &T)) {
    m.kf_est = T;
    current_pose_ = m.kf_est * anchor_rel_;
  }
  return rep;
}

}  // namespace objslam
