// `objslam run`: dataset -> HAL replay backends -> objslam::System -> outputs.
#include "objslam/sim/runner.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/core/params.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool make_dir(const std::string& d) {
  if (d.empty()) return false;
  std::string cur;
  std::stringstream ss(d);
  std::string part;
  if (d[0] == '/') cur = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    ::mkdir(cur.c_str(), 0755);
  }
  struct stat st;
  return ::stat(d.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string history_header() { return "t,id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations\n"; }

void append_history(std::string& h, std::int64_t t_ns, const std::vector<MapRow>& rows) {
  char buf[512];
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "%.6f,%u,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d\n",
                  static_cast<double>(t_ns) * 1e-9, r.id, r.label.c_str(), r.c.x(), r.c.y(), r.c.z(), r.a.x(),
                  r.a.y(), r.a.z(), r.q.w(), r.q.x(), r.q.y(), r.q.z(), r.observations);
    h += buf;
  }
}

void progress_bar(std::size_t i, std::size_t n) {
  const int width = 40;
  const int filled = n ? static_cast<int>(width * i / n) : width;
  std::printf("\r[");
  for (int k = 0; k < width; ++k) std::putchar(k < filled ? '#' : '.');
  std::printf("] %zu/%zu frames", i, n);
  if (i == n) std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

const char* prior_mode_name(PriorMode m) {
  switch (m) {
    case PriorMode::kNone: return "none";
    case PriorMode::kOrientation: return "orientation";
    case PriorMode::kSize: return "size";
    case PriorMode::kFull: return "full";
  }
  return "?";
}

/// False at the first file that cannot be written (its error in diag).
static bool write_outputs(const std::string& out, const RunOptions& opt, const RunResult& res,
                          const std::string& history, const JsonObject* summary, Diagnostics& diag) {
  bool ok = write_map_csv(out + "/map.csv", res.map, diag) &&
            write_trajectory(out + "/trajectory.txt", res.trajectory, diag) &&
            write_timing_csv(out + "/timing.csv", res.stages, res.timing, diag) &&
            write_map_ply(out + "/map.ply", res.map, diag);
  if (ok && opt.write_history) ok = write_file_atomic(out + "/map_history.csv", history, diag);
  if (ok && summary) ok = write_summary_json(out + "/summary.json", *summary, diag);
  return ok;
}

namespace {

/// What every step of one `objslam run` reads or reports to.
struct RunContext {
  const std::string& dataset_dir;
  const std::string& out_dir;
  const RunOptions& opt;
  Diagnostics& diag;
  RunResult& res;
};

/// The replay backends of a run, in front of the System as on a robot.
struct Backends {
  hal::OdometrySource& odom;
  ReplayCamera& camera;
  hal::Detector& detector;  ///< the dataset's detections, or the program's detector
  const ReplayDetector* replay_detector;  ///< null when the program gave a detector
  ReplayImu& imu;
};

/// What the frame loop carries from one frame to the next.
struct LoopState {
  std::size_t seen = 0;  ///< frames read from the camera, skipped ones included
  std::string history = history_header();
  double next_history_t = -1e300;
  std::vector<std::int64_t> anchors;  ///< keyframe per trajectory row
  std::vector<Pose> anchor_rel;
  bool have_prev_t = false;
  std::int64_t prev_t = 0;
  FrameBuffers buffers;  ///< what the backends fill, reused from frame to frame
};

/// The run's priors table (load_priors_table below); nullptr with res.error.
const PriorsTable* run_priors_table(const RunContext& ctx, std::string* source) {
  return load_priors_table(ctx.opt.priors_file, ctx.diag, source, &ctx.res.error);
}

/// Odometry source through the HAL for --odometry gt|file|vo; nullptr on error.
/// A replay source is created in *replay, which must outlive the run.
hal::OdometrySource* select_odometry(const RunContext& ctx, const Dataset& ds, hal::OdometrySource* external,
                                     std::unique_ptr<ReplayOdometry>* replay) {
  const OdometryInput mode = ctx.opt.odometry;
  if (mode == OdometryInput::kGroundTruth) {
    if (ds.groundtruth.empty()) {
      ctx.diag.error(ctx.dataset_dir + "/groundtruth.txt", 0, "--odometry gt needs groundtruth.txt");
      ctx.res.error = "no ground truth for --odometry gt";
      return nullptr;
    }
    *replay = std::make_unique<ReplayOdometry>(ds, ReplayOdometry::Source::kGroundtruth);
    ctx.res.frame = "groundtruth";
    return replay->get();
  }
  if (mode == OdometryInput::kFile) {
    if (ds.odometry.empty()) {
      ctx.diag.error(ctx.dataset_dir + "/odometry.txt", 0, "--odometry file needs odometry.txt");
      ctx.res.error = "no odometry.txt for --odometry file";
      return nullptr;
    }
    *replay = std::make_unique<ReplayOdometry>(ds, ReplayOdometry::Source::kOdometry);
    return replay->get();
  }
  if (!external) ctx.res.error = "--odometry vo is not available in this build";
  return external;
}

enum class FrameUse { kUse, kSkip, kStop };

/// --every, --max-frames and the increasing-timestamp rule for a frame just read.
FrameUse classify_frame(const RunContext& ctx, const hal::RgbdFrame& frame, LoopState& st) {
  const RunOptions& opt = ctx.opt;
  if (opt.every > 1 && (st.seen - 1) % static_cast<std::size_t>(opt.every) != 0) return FrameUse::kSkip;
  if (opt.max_frames > 0 && ctx.res.frames >= static_cast<std::size_t>(opt.max_frames)) return FrameUse::kStop;
  if (st.have_prev_t && frame.t_ns <= st.prev_t) {
    ctx.diag.warning(ctx.dataset_dir, 0,
                     "frame timestamps not increasing at t=" + std::to_string(frame.t_ns) + " ns; frame skipped");
    return FrameUse::kSkip;
  }
  st.have_prev_t = true;
  st.prev_t = frame.t_ns;
  return FrameUse::kUse;
}

/// One frame through odometry, detection, association and optimisation, timed
/// per stage from t0 (before the camera read); its pose joins the trajectory.
void track_frame(const RunContext& ctx, System& sys, Backends& be, const hal::RgbdFrame& frame,
                 Clock::time_point t0, LoopState& st) {
  RunResult& res = ctx.res;
  FrameTiming t;
  const Status fs = process_frame(sys, ctx.opt, frame, be.odom, be.detector, &be.imu, st.buffers, t0, &t);
  if (fs != Status::kOk && fs != Status::kNotFound) {
    ctx.diag.warning(ctx.dataset_dir, 0, std::string("frame t=") + std::to_string(frame.t_ns) + " ns: " + to_string(fs));
  }

  res.timing.push_back(TimingRow{frame.t_ns, {t.odometry, t.detection, t.association, t.optimisation}});
  // Frames before the first odometry and frames held in an odometry gap
  // have no pose of their own: they are counted in summary.json, not written.
  if (sys.pose_valid()) {
    res.trajectory.push_back(TrajectoryRow{frame.t_ns, sys.current_pose()});
    st.anchors.push_back(sys.anchor_keyframe());
    st.anchor_rel.push_back(sys.anchor_relative());
  }
  ++res.frames;
}

/// After a tracked frame: map history, periodic checkpoint of the outputs, progress.
void record_frame(const RunContext& ctx, const System& sys, const hal::RgbdFrame& frame, std::size_t n_total,
                  LoopState& st) {
  const RunOptions& opt = ctx.opt;
  const double ts = static_cast<double>(frame.t_ns) * 1e-9;
  if (opt.write_history && ts >= st.next_history_t) {
    append_history(st.history, frame.t_ns, map_rows(sys));
    st.next_history_t = ts + opt.history_period_s;
  }
  if (opt.checkpoint_frames > 0 && ctx.res.frames % static_cast<std::size_t>(opt.checkpoint_frames) == 0) {
    ctx.res.map = map_rows(sys);
    write_outputs(ctx.out_dir, opt, ctx.res, st.history, nullptr, ctx.diag);
  }
  if (opt.progress) {
    progress_bar(st.seen, n_total);
  } else if (!opt.quiet && n_total >= 500 && st.seen % (n_total / 10) == 0) {
    // Not a terminal: a plain line every 10 % of a long run.
    std::printf("objslam run: %zu/%zu frames\n", st.seen, n_total);
    std::fflush(stdout);
  }
}

/// Every frame of the started camera through the System, until the camera ends or --max-frames.
void replay_frames(const RunContext& ctx, System& sys, Backends& be, std::size_t n_total, LoopState& st) {
  hal::RgbdFrame frame;
  while (true) {
    auto t0 = Clock::now();
    if (!be.camera.read(frame)) break;
    ++st.seen;
    const FrameUse use = classify_frame(ctx, frame, st);
    if (use == FrameUse::kStop) break;
    if (use == FrameUse::kSkip) continue;
    track_frame(ctx, sys, be, frame, t0, st);
    record_frame(ctx, sys, frame, n_total, st);
  }
  be.camera.stop();
  if (ctx.opt.progress) progress_bar(n_total, n_total);
}

/// Final solve, trajectory re-anchored on the final keyframes, final map and counters.
void finish_run(const RunContext& ctx, System& sys, LoopState& st) {
  RunResult& res = ctx.res;
  sys.finish();
  // Re-anchor every frame on its keyframe's final estimate where the solver
  // still holds it (batch: all; online: the last window).
  for (std::size_t k = 0; k < res.trajectory.size(); ++k) {
    Pose T_kf;
    if (st.anchors[k] >= 0 && sys.solver().pose(st.anchors[k], &T_kf)) res.trajectory[k].T_w_c = T_kf * st.anchor_rel[k];
  }
  res.map = map_rows(sys);
  res.counters = sys.counters();
  res.box_correlation = sys.solver().box_correlation();
  res.keyframes = res.counters.keyframes;
  res.landmarks = res.map.size();
  if (ctx.opt.write_history && !res.trajectory.empty()) append_history(st.history, res.trajectory.back().t_ns, res.map);
}

/// The "counters" object of summary.json.
JsonObject counters_json(const SystemCounters& c, const Backends& be) {
  JsonObject counters;
  counters.add("detections", static_cast<std::int64_t>(c.detections))
      .add("detections_refused", static_cast<std::int64_t>(c.detections_refused))
      .add("observations", static_cast<std::int64_t>(c.observations))
      .add("sides_occluded", static_cast<std::int64_t>(c.sides_occluded))
      .add("centroid_observations", static_cast<std::int64_t>(c.centroid_observations))
      .add("depth_observations", static_cast<std::int64_t>(c.depth_observations))
      .add("depth_observations_gated", static_cast<std::int64_t>(c.depth_observations_gated))
      .add("landmarks_created", static_cast<std::int64_t>(c.landmarks_created))
      .add("landmarks_confirmed", static_cast<std::int64_t>(c.landmarks_confirmed))
      .add("landmarks_merged", static_cast<std::int64_t>(c.landmarks_merged))
      .add("landmarks_reinitialised", static_cast<std::int64_t>(c.landmarks_reinitialised))
      .add("landmarks_pruned", static_cast<std::int64_t>(c.landmarks_pruned))
      .add("no_prior_class", static_cast<std::int64_t>(c.no_prior_class))
      .add("init_failed", static_cast<std::int64_t>(c.init_failed))
      .add("odometry_lost", static_cast<std::int64_t>(c.odometry_lost))
      .add("frames_before_odometry", static_cast<std::int64_t>(c.frames_before_odometry))
      .add("odometry_gaps", static_cast<std::int64_t>(c.odometry_gaps))
      .add("frames_held", static_cast<std::int64_t>(c.frames_held))
      .add("gaps_bridged", static_cast<std::int64_t>(c.gaps_bridged))
      .add("odometry_resets", static_cast<std::int64_t>(c.odometry_resets))
      .add("gravity_from_accel", static_cast<std::int64_t>(c.gravity_from_accel))
      .add("gravity_from_floor", static_cast<std::int64_t>(c.gravity_from_floor))
      .add("gravity_from_user", static_cast<std::int64_t>(c.gravity_from_user))
      .add("ill_conditioned", static_cast<std::int64_t>(c.ill_conditioned))
      .add("frames_skipped", be.camera.skipped())
      .add("detections_over_capacity",
           static_cast<std::int64_t>(be.replay_detector ? be.replay_detector->refused() : 0));
  return counters;
}

/// Landmarks of the map its views do not determine (map.csv constrained = 0).
std::int64_t unconstrained_count(const std::vector<MapRow>& map) {
  std::int64_t n = 0;
  for (const MapRow& r : map) n += r.constrained == 0 ? 1 : 0;
  return n;
}

/// summary.json of a finished run: its settings, sizes, counters and diagnostics.
JsonObject run_summary(const RunContext& ctx, const Dataset& ds, const std::string& priors_source, bool depth,
                       const Backends& be) {
  const RunOptions& opt = ctx.opt;
  const RunResult& res = ctx.res;
  JsonObject summary;
  summary.add("dataset", ctx.dataset_dir)
      .add("frames", res.frames)
      .add("keyframes", static_cast<std::int64_t>(res.counters.keyframes))
      .add("landmarks", res.landmarks)
      .add("landmarks_not_constrained", unconstrained_count(res.map))
      .add("odometry", odometry_input_name(opt.odometry))
      .add("frame", res.frame)
      .add("association", opt.association == AssociationMode::kOracle ? "oracle" : "full")
      .add("priors", prior_mode_name(opt.priors))
      .add("priors_table", priors_source)
      .add("solver", opt.solve == SolveMode::kBatch ? "batch" : "online")
      .add("depth", depth)
      .add("every", opt.every)
      .add("seed", static_cast<std::int64_t>(opt.seed))
      .add("camera", ds.camera.source)
      .add("box_correlation", res.box_correlation);
  summary.add("counters", counters_json(res.counters, be));
  summary.add("warnings", ctx.diag.warnings()).add("errors", ctx.diag.errors());
  return summary;
}

/// Creates the output folder; false with res.error.
bool open_output(const RunContext& ctx) {
  if (!make_dir(ctx.out_dir)) {
    ctx.res.error = "cannot create output folder " + ctx.out_dir;
    return false;
  }
  return true;
}

}  // namespace

bool run_dataset(const std::string& dataset_dir, const std::string& out_dir, const RunOptions& opt,
                 ImageLoader* loader, hal::OdometrySource* external_odometry, Diagnostics& diag,
                 RunResult* result) {
  LoadOptions lo;
  lo.camera = opt.camera;
  lo.strict = opt.strict;
  if (!opt.detections.empty()) lo.detections = opt.detections;
  const Dataset ds = load_dataset(dataset_dir, lo, diag);
  if (!ds.ok) {
    *result = RunResult{};
    result->stages = {"odometry", "detection", "association", "optimisation"};
    result->error = "cannot use dataset " + dataset_dir + " (see the errors above)";
    return false;
  }
  RunBackends backends;
  backends.images = loader;
  backends.odometry = external_odometry;
  return run_loaded(ds, dataset_dir, out_dir, opt, backends, diag, result);
}

bool run_loaded(const Dataset& ds, const std::string& source, const std::string& out_dir, const RunOptions& opt,
                const RunBackends& backends, Diagnostics& diag, RunResult* result) {
  RunResult& res = *result;
  res = RunResult{};
  res.stages = {"odometry", "detection", "association", "optimisation"};
  const RunContext ctx{source, out_dir, opt, diag, res};

  if (!open_output(ctx)) return false;
  std::string priors_source;
  const PriorsTable* priors = run_priors_table(ctx, &priors_source);
  if (!priors) return false;
  std::unique_ptr<ReplayOdometry> replay_odom;
  hal::OdometrySource* odom = select_odometry(ctx, ds, backends.odometry, &replay_odom);
  if (!odom) return false;

  ReplayOptions ro;
  ro.load_depth = opt.depth && !ds.monocular;
  // Only visual odometry and a program's detector read colour.
  ro.load_colour = opt.odometry == OdometryInput::kVisual || backends.detector != nullptr;
  PnmImageLoader pnm;
  ImageLoader* img = backends.images ? backends.images : &pnm;
  ReplayCamera camera(ds, ds.has_images ? img : nullptr, diag, ro);
  ReplayDetector replay_detector(ds);
  ReplayImu imu(ds);
  Backends be{*odom, camera, backends.detector ? *backends.detector : replay_detector,
              backends.detector ? nullptr : &replay_detector, imu};

  SystemConfig cfg;
  if (!make_system_config(opt, ro.load_depth, &cfg, &res.error)) return false;
  auto sys = std::make_unique<System>();
  const Status st = sys->init(cfg, ds.camera.K, priors);
  if (st != Status::kOk) {
    res.error = std::string("cannot initialise the system: ") + to_string(st);
    return false;
  }
  if (camera.start() != 0) {
    res.error = "cannot start the replay camera";
    return false;
  }

  LoopState loop;
  replay_frames(ctx, *sys, be, ds.frames.size(), loop);
  finish_run(ctx, *sys, loop);
  const JsonObject summary = run_summary(ctx, ds, priors_source, ro.load_depth, be);

  if (!write_outputs(out_dir, opt, res, loop.history, &summary, diag)) {
    res.error = "cannot write outputs: " + diag.items().back().str();
    return false;
  }
  res.ok = diag.ok(opt.strict);
  if (!res.ok) res.error = opt.strict ? "warnings with --strict" : "errors while reading the dataset";
  return res.ok;
}

const PriorsTable* load_priors_table(const std::string& file, Diagnostics& diag, std::string* source,
                                     std::string* error) {
  static PriorsTable file_table;  // large: kept off the stack
  if (file == "indoor") {
    *source = "builtin:indoor";
    return &PriorsTable::builtin_indoor();
  }
  if (file.empty() || file == "coco80") {
    *source = "builtin:coco80";
    return &PriorsTable::builtin_coco80();
  }
  std::ifstream f(file, std::ios::binary);
  if (!f) {
    diag.error(file, 0, "cannot open priors table");
    *error = "cannot read priors table " + file;
    return nullptr;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  FileReport report{&diag, file};
  if (file_table.parse_csv(text.data(), text.size(), &report_error, &report) != Status::kOk) {
    *error = "invalid priors table " + file + " (see the errors above)";
    return nullptr;
  }
  *source = file;
  return &file_table;
}

/// The System's configuration from the run options, --param values applied in
/// order; false with *error on an unknown parameter or a bad value.
bool make_system_config(const RunOptions& opt, bool use_depth, SystemConfig* cfg, std::string* error) {
  cfg->solve = opt.solve;
  cfg->association = opt.association;
  cfg->priors = opt.priors;
  cfg->use_depth = use_depth;
  cfg->gravity_given = opt.gravity_given;
  cfg->gravity_up_world = opt.gravity_up;
  cfg->params.frontend.gravity_seed = opt.seed;
  for (const auto& kv : opt.params) {
    const Status ps = set_param(&cfg->params, kv.first.c_str(), kv.second);
    if (ps != Status::kOk) {
      *error = "--param " + kv.first + ": " +
               (ps == Status::kNotFound ? std::string("unknown parameter (objslam run --help lists them)")
                                        : std::string("invalid value for this parameter"));
      return false;
    }
  }
  return true;
}

namespace {
/// The System's input of a frame from odometry and accelerometer (detections come later).
SystemInput sensor_input(const RunOptions& opt, const hal::RgbdFrame& frame, hal::OdometrySource& odom, hal::Imu* imu,
                         FrameBuffers& buf) {
  SystemInput in;
  in.t_ns = frame.t_ns;
  in.depth = frame.depth;
  hal::OdometryMeasurement& om = buf.om;
  const bool have_odom = odom.update(frame, om) && om.valid;
  in.odom_valid = have_odom;
  if (have_odom) {
    in.odom_T_w_c = om.pose;
    // --odom-sigma: a per-frame constant covariance; otherwise the core's
    // motion-proportional noise model (PipelineParams, docs/PIPELINE.md).
    in.odom_cov_given = opt.odom_sigma_given;
    in.odom_cov = Mat6::Zero();
    in.odom_cov.diagonal() << Vec3::Constant(opt.odom_sigma_trans * opt.odom_sigma_trans),
        Vec3::Constant(opt.odom_sigma_rot * opt.odom_sigma_rot);
  }
  if (imu && imu->read(frame.t_ns, buf.imu_sample)) {
    in.accel_valid = true;
    in.accel_cam = buf.imu_sample.accel;
  }
  return in;
}

}  // namespace

Status process_frame(System& sys, const RunOptions& opt, const hal::RgbdFrame& frame, hal::OdometrySource& odom,
                     hal::Detector& detector, hal::Imu* imu, FrameBuffers& buf, std::chrono::steady_clock::time_point t0,
                     FrameTiming* timing) {
  SystemInput in = sensor_input(opt, frame, odom, imu, buf);
  timing->odometry = ms_since(t0);

  auto t1 = Clock::now();
  buf.dets.clear();
  detector.detect(frame, buf.dets);
  in.detections = buf.dets.data();
  in.num_detections = buf.dets.size();
  timing->detection = ms_since(t1);

  auto t2 = Clock::now();
  const Status fs = sys.track_and_associate(in);
  timing->association = ms_since(t2);
  auto t3 = Clock::now();
  if (fs == Status::kOk) sys.optimize();
  timing->optimisation = ms_since(t3);
  return fs;
}

const char* odometry_input_name(OdometryInput o) {
  switch (o) {
    case OdometryInput::kGroundTruth: return "gt";
    case OdometryInput::kFile: return "file";
    case OdometryInput::kVisual: return "vo";
  }
  return "?";
}

}  // namespace objslam::sim
