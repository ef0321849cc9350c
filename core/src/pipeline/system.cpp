// objslam::System: front end + solver glue (see system.hpp and
// docs/PIPELINE.md). Everything is allocated in init(); the per-frame calls
// use only the fixed-size members of Impl.
#include "objslam/core/pipeline/system.hpp"

#include <array>
#include <cmath>
#include <Eigen/Cholesky>
#include <new>

#include "objslam/core/factors/centroid_prior.hpp"
#include "objslam/core/factors/depth_obs.hpp"
#include "objslam/core/factors/orientation_prior.hpp"
#include "objslam/core/factors/size_prior.hpp"
#include "objslam/core/frontend/frontend.hpp"
#include "objslam/core/frontend/init.hpp"
#include "objslam/core/frontend/priors.hpp"

namespace objslam {

namespace {
constexpr std::size_t kL = cap::kMaxLandmarks;
double sq(double x) { return x * x; }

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
/// Square-root information of one keyframe step from the motion-proportional
/// odometry noise model (PipelineParams, diagonal in (rho, phi)).
Mat6 sqrt_info_of_motion(const Pose& u, const PipelineParams& pp, int frames) {
  const double n = static_cast<double>(frames < 1 ? 1 : frames);
  const double d = u.t.norm(), th = so3::Log(u.R).norm();
  const double st = std::sqrt(sq(pp.odom_noise_trans_per_m * d) + n * sq(pp.odom_noise_trans_floor));
  const double sr =
      std::sqrt(sq(pp.odom_noise_rot_per_m * d + pp.odom_noise_rot_per_rad * th) + n * sq(pp.odom_noise_rot_floor));
  return odometry_sqrt_info(st, sr);
}

/// Depth interval of a landmark along the camera's optical axis n: centroid
/// depth -+ the ellipsoid's support half-width along n, |diag(s) R^T n|.
struct DepthSpan {
  bool ok = false;
  double near = 0, far = 0;
};
DepthSpan depth_span(const Quadric& q, const Pose& T_w_c) {
  DepthSpan d;
  depth_range(T_w_c, q, &d.near, &d.far);  // of the ellipsoid, or of the box's corners
  d.ok = std::isfinite(d.near) && std::isfinite(d.far);
  return d;
}
}  // namespace

struct System::Impl {
  Solver solver;
  Frontend frontend;
  FrameInput fin;
  FrontendOutput fout;
  std::array<MapLandmark, kL> map{};
  std::size_t map_count = 0;
  const PriorsTable* priors = nullptr;

  // Keyframe / odometry state.
  bool started = false;
  std::uint32_t frame_index = 0;
  std::int64_t kf_id = -1;          ///< last keyframe
  Pose kf_odom;                     ///< odometry pose at the last keyframe
  Pose kf_est;                      ///< estimate of the last keyframe
  std::uint32_t kf_frame = 0;       ///< frame index of the last keyframe
  bool in_gap = false;              ///< odometry lost since the last frame with it
  bool weak_next_link = false;      ///< the next keyframe's odometry link is unknown (reset)
  Pose last_est;
  Vec3 up_default = Vec3(0, 0, 1);

  /// The solver's current landmarks as the front end's MapView.
  MapView refresh_map() {
    map_count = 0;
    const LandmarkTable& t = frontend.landmarks();
    for (std::size_t i = 0; i < t.size(); ++i) {
      MapLandmark& ml = map[map_count];
      if (!solver.landmark(static_cast<std::uint32_t>(t[i].id), &ml.q, &ml.constrained)) continue;
      ml.id = t[i].id;
      ml.label = t[i].label;
      ++map_count;
    }
    return MapView{map.data(), map_count};
  }
};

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
  m.priors = priors ? priors : &PriorsTable::builtin_coco80();
  m.started = false;
  m.frame_index = 0;
  m.kf_id = -1;
  m.in_gap = false;
  m.weak_next_link = false;
  pose_valid_ = false;
  counters_ = SystemCounters{};
  cfg_.params.frontend.oracle_association = cfg.association == AssociationMode::kOracle;
  if (cfg.gravity_given) {
    const Vec3 u = cfg.gravity_up_world.normalized();
    for (int k = 0; k < 3; ++k) cfg_.params.frontend.user_up_w[k] = u(k);
  }
  // --priors none: the front end gets no table either (monocular
  // initialisation then uses the measurement-only size).
  const PriorsTable* fe_priors = cfg.priors == PriorMode::kNone ? nullptr : m.priors;
  Status st = m.frontend.init(cfg_.params.frontend, fe_priors, K);
  if (st != Status::kOk) return st;
  const Solver::Mode mode = cfg.solve == SolveMode::kBatch ? Solver::Mode::kBatch : Solver::Mode::kOnline;
  return m.solver.init(mode, cfg_.params.solver, cfg_.params.factor, K);
}

const Solver& System::solver() const { return impl_->solver; }

std::size_t System::footprint_bytes() const {
  return sizeof(System) + (impl_ ? sizeof(Impl) + impl_->solver.allocated_bytes() : 0);
}

std::size_t System::num_landmarks() const { return impl_ ? impl_->frontend.landmarks().size() : 0; }

bool System::landmark(std::size_t i, LandmarkInfo* out) const {
  if (!impl_ || i >= impl_->frontend.landmarks().size()) return false;
  const LandmarkMeta& meta = impl_->frontend.landmarks()[i];
  Quadric q;
  bool constrained = false;
  if (!impl_->solver.landmark(static_cast<std::uint32_t>(meta.id), &q, &constrained)) return false;
  out->id = static_cast<std::uint32_t>(meta.id);
  out->label = meta.label;
  out->q = q;
  out->observations = meta.observations;
  out->confirmed = meta.confirmed;
  out->constrained = constrained;
  out->instance = meta.instance;
  return true;
}

bool System::size_prior_in_use(const DetectionOutcome& o) const {
  return (cfg_.priors == PriorMode::kFull || cfg_.priors == PriorMode::kSize) && cfg_.params.factor.use_size_prior &&
         o.prior && o.prior->has_size();
}

LandmarkPriors System::priors_of(const DetectionOutcome& o, const Vec3& up, Quadric* q0) const {
  // Priors of a new landmark (paper Eq. (3)). The orientation target also
  // re-orders the initial quadric's axes to match the gravity-aligned frame.
  const FactorParams& fa = cfg_.params.factor;
  LandmarkPriors pr;
  // Started in video from boxes cut by the border: its centroid and extent are
  // the visible part's, biased, so it refines with the poses held until a whole
  // view restarts it (Frontend::reinit_from_whole_view; a restart passes here
  // again with the flag off). Without the hold such landmarks matured on their
  // depth and moved the trajectory (docs/FRONTEND.md, "Objects that stay at the
  // image edge").
  pr.hold_poses = o.init_cut_in_video;
  *q0 = o.init;
  Vec3 s_alpha = sorted3(o.s_o);
  if (o.prior) {
    s_alpha = o.prior->semi_axes_sorted();
    OrientationTarget ot;
    bool oriented = false;
    if (orientation_prior_target(o.prior->orientation, o.init, up, fa, &ot) == Status::kOk) {
      q0->R = ot.R_init;
      q0->s = ot.s;
      if ((cfg_.priors == PriorMode::kFull || cfg_.priors == PriorMode::kOrientation) && fa.use_orientation_prior) {
        pr.use_orientation = true;
        pr.R_alpha = ot.R_alpha;
        pr.rot_sigma = ot.sigma;
        oriented = true;
      }
    }
    if (size_prior_in_use(o)) {
      // With axis 2 held along up and a class whose vertical extent is known
      // (vertical / horizontal), the height goes with axis 2 and only the
      // horizontal axes are sorted (size_prior_target_up).
      const bool up_form = fa.size_prior_up_axis && oriented && o.prior->orientation != static_cast<std::uint8_t>(OrientationCode::kUncertain);
      const SizePriorTarget st =
          up_form ? size_prior_target_up(0.5 * Vec3(o.prior->length, o.prior->width, o.prior->height), ot.s,
                                         o.confidence, fa.k_s)
                  : size_prior_target(s_alpha, o.s_o, o.confidence, fa.k_s);
      pr.use_size = true;
      pr.size_up_axis = up_form;
      pr.s_hat_sorted = st.s_hat;
      pr.size_sigma = st.sigma;
      pr.s_class = st.s_alpha;
    }
  }
  // Centroid factor from depth: a measurement (t_alpha from the depth-based
  // initial centroid), used in every prior mode when depth gave it. Not from
  // a box cut by the border: that depth sees only the visible part, and as a
  // measurement it also made the landmark mature (acting on the poses) at
  // once; in batch a few such landmarks moved the poses and lowered the other
  // objects' IoU (3rscan-like, 20 seeds: batch IoU 0.420 -> 0.398).
  if (o.centroid_source == CentroidSource::kDepth && fa.use_centroid_prior && !o.init_cut_by_border) {
    pr.use_centroid = true;
    pr.t_alpha = o.centroid_w;
    pr.centroid_sigma = centroid_prior_sigma(s_alpha, fa.k_t);
  }
  // A box-shaped class is a box only with its extents and its up axis known
  // (size and orientation priors, i.e. --priors full): a box's outline
  // depends on its yaw and its extent along the ray more than an
  // ellipsoid's, and without those priors the corners' fit ran away
  // (Table IV, fr3-like: orientation only, a table's size error 0.76 -> 1.89
  // m; size only, a table's centroid 0.09 -> 0.31 m). The ellipsoid stays
  // the safer model of an unknown extent.
  if (o.prior && cfg_.params.pipeline.box_shaped_tables && o.prior->box_shaped() && pr.use_size &&
      pr.use_orientation)
    q0->shape = QuadricShape::kBox;
  return pr;
}

Status System::track_and_associate(const SystemInput& in) {
  if (!impl_) return Status::kInvalidInput;
  Impl& m = *impl_;
  ++counters_.frames;
  last_keyframe_ = false;
  const std::uint32_t frame = m.frame_index++;
  Pose T_pred, rel_kf;
  bool odom_ok = false;
  if (!predict_pose(in, &T_pred, &rel_kf, &odom_ok)) return Status::kOk;  // held: no output
  Vec3 up;
  const Status fs = run_frontend(in, T_pred, &up);
  if (fs != Status::kOk) return fs;
  const bool keyframe = decide_keyframe(in, T_pred, odom_ok, frame, &rel_kf);
  m.started = true;
  feed_solver(keyframe, up);
  anchor_kf_ = m.kf_id;
  anchor_rel_ = rel_kf;
  current_pose_ = m.kf_est * rel_kf;
  m.last_est = current_pose_;
  return Status::kOk;
}

// 1. Pose prediction. False when the frame is held (odometry expected but missing).
bool System::predict_pose(const SystemInput& in, Pose* T_pred_out, Pose* rel_kf_out, bool* odom_ok_out) {
  Impl& m = *impl_;
  // The prediction is the last keyframe's estimate composed with the
  // odometry delta since that keyframe, T_kf^odom^-1 T_cur^odom. Keyframes
  // are only taken on frames with odometry, so T_kf^odom is always a real
  // reading: after a gap the same formula bridges it with the delta across
  // the gap, and no odometry factor is ever built from a held pose.
  const bool odom_ok = in.odom_valid && in.odom_T_w_c.allFinite();
  *odom_ok_out = odom_ok;
  if (!odom_ok) ++counters_.odometry_lost;
  if (cfg_.odometry_expected && !odom_ok) {
    last_keyframe_ = false;
    pose_valid_ = false;
    if (!m.started) {
      ++counters_.frames_before_odometry;  // anchored when odometry first arrives
    } else {
      if (!m.in_gap) ++counters_.odometry_gaps;
      m.in_gap = true;
      ++counters_.frames_held;  // hold and flag: the held pose is not output
    }
    return false;
  }
  if (cfg_.odometry_expected && m.started && in.odom_reset) {
    // New odometry frame: re-anchor it on the last estimate; the motion since
    // the last keyframe is unknown, so its link is weak.
    m.kf_odom = in.odom_T_w_c * (m.kf_est.inverse() * m.last_est).inverse();
    m.weak_next_link = true;
    ++counters_.odometry_resets;
  } else if (m.in_gap) {
    ++counters_.gaps_bridged;
  }
  m.in_gap = false;
  pose_valid_ = true;
  Pose& T_pred = *T_pred_out;
  Pose& rel_kf = *rel_kf_out;  // T_kf_cur
  if (!m.started) {
    T_pred = odom_ok ? in.odom_T_w_c : Pose::Identity();
  } else if (odom_ok) {
    rel_kf = m.kf_odom.inverse() * in.odom_T_w_c;
    T_pred = m.kf_est * rel_kf;
  } else {
    // No odometry source at all: the camera is held (counted as lost).
    T_pred = m.last_est;
    rel_kf = m.kf_est.inverse() * T_pred;
  }
  T_pred.R = so3::normalize(T_pred.R);
  if (!m.started) m.up_default = T_pred.R * Vec3(0, -1, 0);  // level-camera assumption (last resort)
  return true;
}

// 2. Front end (gravity, SORT, association, initialisation, life cycle) and the up vector.
Status System::run_frontend(const SystemInput& in, const Pose& T_pred, Vec3* up_out) {
  Impl& m = *impl_;
  m.fin.t_ns = in.t_ns;
  m.fin.detections.clear();
  counters_.detections += in.num_detections;
  for (std::size_t i = 0; i < in.num_detections; ++i)
    if (!m.fin.detections.push_back(in.detections[i])) ++counters_.detections_refused;
  m.fin.depth = cfg_.use_depth ? in.depth : DepthView{};
  m.fin.T_w_c = T_pred;
  m.fin.up_valid = false;
  m.fin.accel_cam.clear();
  if (in.accel_valid && in.accel_cam.allFinite()) m.fin.accel_cam.push_back(in.accel_cam);
  const MapView view = m.refresh_map();
  const Status fs = m.frontend.process(m.fin, view, &m.fout);
  if (fs != Status::kOk) return fs;
  Vec3 up = m.fout.up_w;
  switch (m.fout.gravity_source) {
    case GravitySource::kAccelerometer: ++counters_.gravity_from_accel; break;
    case GravitySource::kFloorPlane: ++counters_.gravity_from_floor; break;
    default:
      if (cfg_.gravity_given) ++counters_.gravity_from_user;
      else up = m.up_default;
  }
  up_w_ = up;
  *up_out = up;
  return Status::kOk;
}

// 3. Keyframe decision and, on a keyframe, its odometry factor.
bool System::decide_keyframe(const SystemInput& in, const Pose& T_pred, bool odom_ok, std::uint32_t frame,
                             Pose* rel_kf) {
  Impl& m = *impl_;
  const FactorParams& fa = cfg_.params.factor;
  const PipelineParams& pp = cfg_.params.pipeline;
  bool has_new = false, has_obs = false;
  for (const DetectionOutcome& o : m.fout.detections) {
    has_new |= o.action == DetectionAction::kNewLandmark || o.reinit;
    has_obs |= o.action != DetectionAction::kIgnored;
  }
  bool keyframe = !m.started;
  if (m.started) {
    const Pose d = m.kf_est.inverse() * T_pred;
    const std::uint32_t gap = frame - m.kf_frame;
    const bool moved = d.t.norm() >= pp.keyframe_min_trans_m || so3::Log(d.R).norm() >= pp.keyframe_min_rot_rad;
    // A new landmark must enter with an observation, so it forces a keyframe.
    keyframe = has_new || (has_obs && (moved || gap >= static_cast<std::uint32_t>(pp.keyframe_max_gap)));
  }
  if (keyframe) {
    const int frames_between = m.started ? static_cast<int>(frame - m.kf_frame) : 1;
    const Pose u = m.started ? m.kf_est.inverse() * T_pred : Pose::Identity();
    Mat6 W = in.odom_cov_given ? sqrt_info_of(in.odom_cov, fa, frames_between)
                               : sqrt_info_of_motion(u, pp, frames_between);
    // No odometry source, or a reset source: the link only keeps the system connected.
    if (!odom_ok || m.weak_next_link) W *= 0.01;
    const std::int64_t id = m.solver.add_keyframe(in.t_ns, T_pred, u, W);
    if (id < 0) {
      keyframe = false;  // refused (batch full): counted by the solver
    } else {
      m.kf_id = id;
      m.kf_frame = frame;
      m.kf_est = T_pred;
      if (odom_ok) m.kf_odom = in.odom_T_w_c;
      m.weak_next_link = false;
      *rel_kf = Pose::Identity();
      ++counters_.keyframes;
      last_keyframe_ = true;
    }
  }
  return keyframe;
}

// 4. The solver's side: remove pruned/merged, add new landmarks and box factors.
bool System::surface_depth_of(const DetectionOutcome& o, const Detection& d, const BoxMask& mask,
                              DepthMeasurement* dm) {
  Impl& m = *impl_;
  const FactorParams& fa = cfg_.params.factor;
  // The surface depth on the box centre's ray (factors/depth_obs.hpp), gated
  // as the depth centroid is: only a box that is its object's whole outline
  // has its centre on the object. And only for a landmark with a class size
  // prior (FactorParams::depth_obs_sized): without one it trades its extent
  // along the ray against the range, so the range anchors nothing.
  bool use_d = false;
  if (fa.k_d > 0.0 && o.centroid_source == CentroidSource::kDepth && mask.count() == 4 &&
      (!fa.depth_obs_sized || size_prior_in_use(o)) &&
      box_center_depth(d.box, m.fin.depth, cfg_.params.frontend, &dm->z) == Status::kOk) {
    dm->ray = backproject(K_, 0.5 * (d.box[0] + d.box[2]), 0.5 * (d.box[1] + d.box[3]), 1.0);
    dm->sigma = depth_obs_sigma(d.box, dm->z, K_, fa.k_d, fa.depth_sigma_z2);
    use_d = dm->sigma > 0.0 && std::isfinite(dm->sigma);
    // The patch must see this object's surface where the estimate puts it:
    // within depth_gate_sigma sigma of the depth at which the ray enters the
    // landmark's estimate at this keyframe. Anything else is another
    // surface (an object in front whose box covers no whole side, the
    // background, the far side seen through a chair's open back) or an
    // estimate not yet good enough along the ray, whose pull turns its
    // extent error into a centroid error (fr3-like, docs/SOLVER.md: with
    // the poses held, the floor objects still lost). Decided once, here,
    // so that the term does not come and go with the state.
    // depth_gate_sigma <= 0: the older range gate, the landmark's whole
    // depth range +- 3 sigma, its semi-axes capped at the class prior's
    // largest half-extent (a landmark inflated along the ray would admit the
    // nearer surfaces that inflate it further).
    Quadric q;
    if (use_d && m.solver.landmark(static_cast<std::uint32_t>(o.landmark_id), &q)) {
      if (fa.depth_gate_sigma > 0.0) {
        double lam = 0;
        use_d = predict_surface_depth(m.kf_est, q, dm->ray, &lam, nullptr, nullptr) == Status::kOk &&
                std::abs(dm->z - lam) <= fa.depth_gate_sigma * dm->sigma;
      } else {
        if (o.prior && o.prior->has_size()) q.s = q.s.cwiseMin(o.prior->semi_axes_sorted()(2));
        double z_near = 0, z_far = 0;
        depth_range(m.kf_est, q, &z_near, &z_far);
        use_d = dm->z >= z_near - 3.0 * dm->sigma && dm->z <= z_far + 3.0 * dm->sigma;
      }
      if (!use_d) ++counters_.depth_observations_gated;
    }
  }
  return use_d;
}

void System::feed_solver(bool keyframe, const Vec3& up) {
  Impl& m = *impl_;
  const FactorParams& fa = cfg_.params.factor;
  for (std::int32_t id : m.fout.pruned)
    if (m.solver.remove_landmark(static_cast<std::uint32_t>(id)) == Status::kOk) ++counters_.landmarks_pruned;
  for (const LandmarkMerge& g : m.fout.merged)
    if (m.solver.remove_landmark(static_cast<std::uint32_t>(g.removed)) == Status::kOk) ++counters_.landmarks_merged;
  counters_.landmarks_confirmed += m.fout.confirmed.size();
  if (!keyframe) return;
  const std::size_t n = m.fout.detections.size();
  std::array<bool, cap::kMaxDetections> failed{};
  for (std::size_t i = 0; i < n; ++i) {
    const DetectionOutcome& o = m.fout.detections[i];
    if (o.action != DetectionAction::kNewLandmark && !o.reinit) continue;
    // A restart (Frontend::reinit_from_whole_view) replaces the landmark's estimate and its factors.
    if (o.reinit && m.solver.remove_landmark(static_cast<std::uint32_t>(o.landmark_id)) == Status::kOk)
      ++counters_.landmarks_reinitialised;
    Quadric q0;
    const LandmarkPriors pr = priors_of(o, up, &q0);
    if (!o.prior) ++counters_.no_prior_class;
    if (m.solver.add_landmark(static_cast<std::uint32_t>(o.landmark_id), q0, pr) != Status::kOk) {
      ++counters_.init_failed;
      failed[i] = true;
      continue;
    }
    if (!o.reinit) ++counters_.landmarks_created;
  }
  // Depth spans of the observed landmarks at this keyframe, for the occlusion
  // masks (a side hidden by a nearer object is not the object's outline).
  const PipelineParams& pp = cfg_.params.pipeline;
  std::array<DepthSpan, cap::kMaxDetections> span{};
  for (std::size_t i = 0; i < n && pp.mask_occluded_sides; ++i) {
    const DetectionOutcome& o = m.fout.detections[i];
    Quadric q;
    bool held = false;
    // A held landmark (LandmarkPriors::hold_poses) is no occluder: its estimate is the visible part's.
    if (o.action != DetectionAction::kIgnored && !failed[i] &&
        m.solver.landmark(static_cast<std::uint32_t>(o.landmark_id), &q, nullptr, &held) && !held)
      span[i] = depth_span(q, m.kf_est);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const DetectionOutcome& o = m.fout.detections[i];
    if (o.action == DetectionAction::kIgnored || failed[i]) continue;
    const Detection& d = m.fin.detections[i];
    BoxMask mask = border_mask(d.box, K_, fa.border_margin_px);
    for (std::size_t j = 0; j < n && span[i].ok; ++j) {
      const DetectionOutcome& oj = m.fout.detections[j];
      if (j == i || !span[j].ok || oj.landmark_id == o.landmark_id || !(span[j].far < span[i].near)) continue;
      counters_.sides_occluded +=
          static_cast<std::uint64_t>(occluded_sides(d.box, m.fin.detections[j].box, pp.occlusion_margin_px, &mask));
    }
    // The depth centroid as an observation (factors/centroid_obs.hpp): only
    // from a box with all four sides its object's outline (not cut by the
    // border, not occluded), whose depth then sees the object itself.
    const bool centroid = fa.k_c > 0.0 && o.centroid_source == CentroidSource::kDepth && mask.count() == 4;
    const double c_sigma = centroid ? centroid_obs_sigma(d.box, o.centroid_c.z(), K_, fa.k_c) : 0.0;
    const bool use_c = centroid && c_sigma > 0.0 && std::isfinite(c_sigma);
    DepthMeasurement dm;
    const bool use_d = surface_depth_of(o, d, mask, &dm);
    if (m.solver.add_observation(m.kf_id, static_cast<std::uint32_t>(o.landmark_id), d.box, mask,
                                 use_c ? &o.centroid_c : nullptr, c_sigma, use_d ? &dm : nullptr) == Status::kOk) {
      ++counters_.observations;
      if (use_c) ++counters_.centroid_observations;
      if (use_d) ++counters_.depth_observations;
    }
  }
}

SolveReport System::optimize() {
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
