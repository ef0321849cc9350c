// objslam-live: camera -> detector -> odometry -> core, headless.
//
//   objslam-live --camera libcamera|video:PATH|dataset:DIR|INDEX [--model M.onnx --classes C.names]
//                [--out DIR] [--frames N] [--intrinsics fx,fy,cx,cy] [--save-every N]
//                [--net-size W,H] [--max-trajectory N] [--odometry auto|vo|gt|file|none]
//                [--odometry-max-age-ms MS] [--realtime] [--stall-limit N]
//                [--checkpoint-every N] [--resume DIR] [--fault PLAN]
//
// Writes DIR/trajectory.txt and DIR/map.csv (the files of `objslam run`, by
// the same writers in io/, so `objslam eval` reads a live run) and
// DIR/stats.txt every --save-every frames, at every checkpoint and on exit
// (end of stream, --frames reached, SIGINT or SIGTERM), each atomically
// (temp file, fsync, rename). Memory is bounded: the camera, detector and
// core buffers are allocated at start; the trajectory keeps at most
// --max-trajectory poses (when full, every second one is dropped and the
// decimation counted).
//
// Odometry (--odometry auto): the RGB-D visual odometry when the camera
// delivers depth (dataset:DIR with depth images); otherwise none, said once
// as a warning and counted per frame in stats.txt (frames_without_odometry):
// the map is then built with the camera held fixed. gt / file: a dataset's
// groundtruth.txt / odometry.txt (dataset:DIR only).
//
// Faults (docs/PLATFORM.md, "Faults"): empty reads of a camera that has not
// ended are a stall (counted; after --stall-limit empty reads in a row the
// run stops, 0 = wait for ever); a frame whose time stamp repeats or goes
// back is skipped and counted; odometry older than --odometry-max-age-ms is
// not used (the core holds the pose and bridges the gap); with --realtime
// (always for a device) a frame that arrives while the detector and core
// are still busy with an earlier one is dropped and counted, so the loop
// never falls behind the camera. --fault PLAN injects these faults
// (hal/fault_injection.hpp).
//
// Checkpoints (objslam/apps/checkpoint.hpp, shared with objslam_ros): every --checkpoint-every keyframes and on
// exit, a journal of the core's inputs in DIR/checkpoint/; --resume DIR
// rebuilds the core from it, checks it against the checkpoint's
// fingerprint and continues the run in DIR.
//
// Exit status: 0 normal end (also after SIGINT/SIGTERM); 1 bad arguments,
// model, checkpoint or output failure; 2 no camera (e.g. -ENODEV: "no
// camera found") or a camera that stopped delivering.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <climits>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core_bridge.hpp"
#include "live_counters.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/hal/fault_injection.hpp"
#include "objslam/hal/stub.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/platform/onnx_detector.hpp"
#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/platform/video_camera.hpp"
#include "objslam/sim/dataset.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/replay.hpp"
#if defined(OBJSLAM_HAVE_LIBCAMERA)
#include "objslam/platform/libcamera_camera.hpp"
#endif

using namespace objslam;
using namespace objslam::platform;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct StageTimer {
  const char* name;
  double sum_ms = 0, max_ms = 0;
  std::uint64_t n = 0;
  void add(double ms) {
    sum_ms += ms;
    if (ms > max_ms) max_ms = ms;
    ++n;
  }
};

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int usage(const char* msg) {
  if (msg) std::fprintf(stderr, "objslam-live: %s\n", msg);
  std::fprintf(stderr,
               "usage: objslam-live --camera libcamera|video:PATH|dataset:DIR|INDEX [--model M.onnx --classes C.names]\n"
               "                    [--out DIR] [--frames N] [--intrinsics fx,fy,cx,cy] [--save-every N]\n"
               "                    [--net-size W,H] [--max-trajectory N] [--odometry auto|vo|gt|file|none]\n"
               "                    [--odometry-max-age-ms MS] [--realtime] [--stall-limit N]\n"
               "                    [--checkpoint-every N] [--resume DIR] [--fault PLAN]\n");
  return 1;
}

enum class OdomChoice { kAuto, kVo, kGt, kFile, kNone };

struct Options {
  std::string camera_arg, model, classes, out_dir = "objslam_live_out", resume_dir, fault;
  long max_frames = 0, save_every = 30, max_traj = 100000, stall_limit = 50, checkpoint_every = 10;
  double odom_max_age_ms = 100;
  int net_w = 640, net_h = 640;
  OdomChoice odometry = OdomChoice::kAuto;
  bool realtime = false, out_given = false;
  Intrinsics K;
  bool have_K = false;
};

/// -1 when the options are good, else the exit status.
int parse_options(int argc, char** argv, Options& o) {
  cli::Parser p("objslam-live");
  std::string out;
  p.text("--camera", &o.camera_arg)
      .text("--model", &o.model)
      .text("--classes", &o.classes)
      .text("--out", &out)
      .text("--resume", &o.resume_dir)
      .text("--fault", &o.fault)
      .flag("--realtime", &o.realtime)
      .choice("--odometry", &o.odometry,
              {{"auto", OdomChoice::kAuto}, {"vo", OdomChoice::kVo}, {"gt", OdomChoice::kGt},
               {"file", OdomChoice::kFile}, {"none", OdomChoice::kNone}})
      .value("--frames", cli::integer(&o.max_frames, 0, LONG_MAX, "must be >= 0"))
      .value("--save-every", cli::integer(&o.save_every, 1, LONG_MAX, "must be >= 1"))
      .value("--max-trajectory", cli::integer(&o.max_traj, 2, LONG_MAX, "must be >= 2"))
      .value("--stall-limit", cli::integer(&o.stall_limit, 0, LONG_MAX, "must be >= 0"))
      .value("--checkpoint-every", cli::integer(&o.checkpoint_every, 0, LONG_MAX, "must be >= 0"))
      .value("--odometry-max-age-ms", cli::real(&o.odom_max_age_ms, [](double v) { return v >= 0; }, "must be >= 0"))
      .value("--net-size",
             [&o](const std::string& v, std::string* why) {
               return std::sscanf(v.c_str(), "%d,%d", &o.net_w, &o.net_h) == 2 || (*why = "must be W,H", false);
             })
      .value("--intrinsics", [&o](const std::string& v, std::string* why) {
        o.have_K = std::sscanf(v.c_str(), "%lf,%lf,%lf,%lf", &o.K.fx, &o.K.fy, &o.K.cx, &o.K.cy) == 4;
        return o.have_K || (*why = "must be fx,fy,cx,cy", false);
      });
  const cli::Parser::Result r = p.parse(argc, argv);
  if (r == cli::Parser::Result::kHelp) return usage(nullptr), 0;
  if (r == cli::Parser::Result::kError) return usage(p.error().c_str());
  if (o.camera_arg.empty()) return usage("--camera is required");
  if (o.model.empty() != o.classes.empty()) return usage("--model and --classes go together");
  o.out_given = !out.empty();
  if (o.out_given) o.out_dir = out;
  if (!o.resume_dir.empty()) {
    // A resumed run continues in the folder it resumes: its outputs replace
    // the interrupted run's, and its checkpoints extend the same journal.
    if (o.out_given && out != o.resume_dir) return usage("--resume DIR continues in DIR: --out must be DIR or absent");
    o.out_dir = o.resume_dir;
  }
  return -1;
}

/// c once started, or null after saying why it would not start.
template <class Cam>
std::unique_ptr<hal::Camera> started(std::unique_ptr<Cam> c) {
  const int r = c->start();
  if (r < 0) {
    std::fprintf(stderr, "objslam-live: no camera: %s (%s)\n", c->last_error().c_str(), std::strerror(-r));
    return nullptr;
  }
  return c;
}

enum { kRead, kDetect, kOdom, kTrack, kSolve, kStages };

/// A recorded sequence as the camera (dataset:DIR): its frames in order with
/// their depth, its detections.csv as the detector unless --model is given,
/// its trajectories for --odometry gt|file.
struct DatasetSource {
  io::Diagnostics diag;
  sim::Dataset ds;
  sim::OpenCvImageLoader loader;
};

/// The running program: devices, core, bounded trajectory, timers.
struct Live {
  Options opt;
  // Inner devices first: the fault wrappers below refer to them.
  std::unique_ptr<DatasetSource> dataset;
  std::unique_ptr<hal::Camera> inner_cam;
  std::unique_ptr<hal::Detector> inner_det;
  std::unique_ptr<hal::OdometrySource> inner_odom;  ///< non-VO sources (dataset trajectories)
  RgbdOdometry vo;
  hal::FaultPlan plan;
  std::unique_ptr<hal::FaultyCamera> faulty_cam;
  std::unique_ptr<hal::FaultyDetector> faulty_det;
  std::unique_ptr<hal::FaultyOdometry> faulty_odom;
  hal::Camera* cam = nullptr;       ///< what the loop reads (the wrapper with --fault)
  hal::Detector* det = nullptr;
  hal::OdometrySource* odom = nullptr;  ///< null: no odometry (camera held fixed)
  bool odom_is_vo = false;
  OnnxDetector* onnx = nullptr;
  bool is_file = false;  ///< a file or recorded sequence: can be read again, ends
  bool realtime = false;

  live::CoreBridge core;
  bool core_ready = false;
  std::vector<io::TrajectoryRow> traj;
  live::LiveCounters c;
  std::uint64_t idle_reads = 0;
  std::int64_t last_t_ns = 0;
  bool have_last = false;
  std::int64_t busy_until_ns = INT64_MIN;
  std::int64_t t_offset_ns = 0;    ///< resumed device run: its clock restarted
  bool check_offset = false;
  StageTimer st[kStages] = {{"read"}, {"detect"}, {"odometry"}, {"track"}, {"solve"}};
  hal::RgbdFrame frame;
  hal::DetectionList dets;

  // Checkpoint state.
  checkpoint::Journal journal{""};  ///< in ckpt_dir(), set once the options are read
  bool journal_depth = false;
  std::uint64_t replayed = 0;      ///< frames rebuilt from the checkpoint by --resume
  std::uint64_t vo_mismatch = 0;   ///< resumed VO disagreed with the journal

  std::string ckpt_dir() const { return opt.out_dir + "/checkpoint"; }

  const char* odometry_name() const { return odom ? odom->name() : "none (camera held fixed)"; }

  std::string stats_text() const {
    char buf[256];
    std::string s;
    std::snprintf(buf, sizeof buf, "core %s\nlandmarks %zu\nodometry %s\n", core.description(), core.landmarks(),
                  odometry_name());
    s += buf;
    const hal::CameraStats cs = cam->stats();
    std::snprintf(buf, sizeof buf,
                  "camera delivered %llu dropped_sequence %llu dropped_timestamp %llu restarts %llu\n",
                  static_cast<unsigned long long>(cs.delivered), static_cast<unsigned long long>(cs.dropped_sequence),
                  static_cast<unsigned long long>(cs.dropped_timestamp), static_cast<unsigned long long>(cs.restarts));
    s += buf;
    std::snprintf(buf, sizeof buf, "detections_overflow %llu\nframes_replayed %llu\n",
                  static_cast<unsigned long long>(onnx ? onnx->overflow() : 0),
                  static_cast<unsigned long long>(replayed));
    s += buf;
    s += live::counters_text(c);
    s += core.counters_text();
    for (const StageTimer& t : st) {
      std::snprintf(buf, sizeof buf, "stage %-10s n %llu mean_ms %.3f max_ms %.3f\n", t.name,
                    static_cast<unsigned long long>(t.n), t.n ? t.sum_ms / static_cast<double>(t.n) : 0.0,
                    t.max_ms);
      s += buf;
    }
    return s;
  }

  /// "objslam-live: path: error: reason" for each file that could not be written.
  static void print_write_errors(const io::Diagnostics& wd) {
    for (const auto& d : wd.items()) std::fprintf(stderr, "objslam-live: %s\n", d.str().c_str());
  }

  bool save() {
    io::Diagnostics wd;
    const std::string& d = opt.out_dir;
    const bool ok = io::write_trajectory(d + "/trajectory.txt", traj, wd) && core.write_map(d + "/map.csv", wd) &&
                    io::write_file_atomic(d + "/stats.txt", stats_text(), wd);
    if (!ok) print_write_errors(wd);
    return ok;
  }

  /// A checkpoint: the new journal segment, the outputs, then the manifest
  /// (the commit point). False when a file cannot be written.
  bool checkpoint() {
    if (!core_ready) return true;
    io::Diagnostics wd;
    if (!journal.write_segment(wd)) {
      print_write_errors(wd);
      return false;
    }
    ++c.checkpoints;
    if (!save()) return false;
    checkpoint::Manifest m;
    m.camera = opt.camera_arg;
    m.last_t_ns = last_t_ns;
    m.depth = journal_depth;
    m.fingerprint = core.fingerprint();
    m.K = opt.K;
    m.counts = live::to_counts(c);
    if (!journal.commit(m, wd)) {
      print_write_errors(wd);
      return false;
    }
    return true;
  }

  /// Intrinsics of the frame (given, the camera's, or a guess), and the core
  /// started on the first frame; false (exit 1) when it cannot start.
  bool prepare(hal::RgbdFrame& f) {
    Intrinsics& K = opt.K;
    if (!opt.have_K) {
      if (f.intrinsics.fx > 0) {
        K = f.intrinsics;
      } else {
        // No calibration given: a generic guess (about 60 degrees field of view).
        K.fx = K.fy = 0.9 * f.colour.width;
        K.cx = 0.5 * f.colour.width;
        K.cy = 0.5 * f.colour.height;
        std::fprintf(stderr, "objslam-live: warning: no --intrinsics, guessing fx=fy=%.1f\n", K.fx);
      }
      opt.have_K = true;
    }
    if (K.width <= 0 || K.height <= 0) {  // --intrinsics gives no image size
      K.width = f.colour.width;
      K.height = f.colour.height;
    }
    if (f.intrinsics.fx <= 0) {
      f.intrinsics.fx = K.fx;
      f.intrinsics.fy = K.fy;
      f.intrinsics.cx = K.cx;
      f.intrinsics.cy = K.cy;
    }
    if (core_ready) return true;
    return start_core(f.depth.valid());
  }

  /// Picks the odometry (auto: the VO when there is depth) and starts the core.
  bool start_core(bool depth) {
    if (!choose_odometry(depth)) return false;
    if (!odom)
      std::fprintf(stderr, "objslam-live: warning: no odometry: the map is built with the camera held fixed\n");
    if (const Status s = core.init(opt.K, odom != nullptr); s != Status::kOk) {
      std::fprintf(stderr, "objslam-live: core init failed: %s\n", to_string(s));
      return false;
    }
    core_ready = true;
    return true;
  }

  bool choose_odometry(bool depth) {
    OdomChoice o = opt.odometry;
    if (o == OdomChoice::kAuto) o = depth ? OdomChoice::kVo : OdomChoice::kNone;
    hal::OdometrySource* src = nullptr;
    if (o == OdomChoice::kVo) {
      if (!depth) {
        std::fprintf(stderr, "objslam-live: --odometry vo needs a camera with depth (dataset:DIR with depth images)\n");
        return false;
      }
      src = &vo;
      odom_is_vo = true;
    } else if (o == OdomChoice::kGt || o == OdomChoice::kFile) {
      if (!dataset) {
        std::fprintf(stderr, "objslam-live: --odometry gt|file needs --camera dataset:DIR\n");
        return false;
      }
      inner_odom = std::make_unique<sim::ReplayOdometry>(
          dataset->ds, o == OdomChoice::kGt ? sim::ReplayOdometry::Source::kGroundtruth : sim::ReplayOdometry::Source::kOdometry);
      src = inner_odom.get();
    }
    if (src && !plan.empty()) {
      faulty_odom = std::make_unique<hal::FaultyOdometry>(*src, plan);
      src = faulty_odom.get();
    }
    odom = src;
    return true;
  }

  /// The odometry of a frame for the core: invalid when there is none, it
  /// failed, or it is older than --odometry-max-age-ms (a source that
  /// stopped updating; the core then holds the pose and bridges the gap).
  hal::OdometryMeasurement odometry_of(const hal::RgbdFrame& f) {
    hal::OdometryMeasurement om;
    om.t_ns = f.t_ns;
    if (!odom) {
      ++c.no_odometry;
      return om;
    }
    const bool ok = odom->update(f, om) && om.valid;
    const double age_ms = static_cast<double>(f.t_ns - om.t_ns) * 1e-6;
    if (ok && age_ms > opt.odom_max_age_ms) {
      ++c.odometry_stale;
      om.valid = false;
    } else if (!ok) {
      om.valid = false;
    }
    if (!om.valid) ++c.no_odometry;
    return om;
  }

  /// Core on one frame's inputs; the frame joins the journal and, with a
  /// pose of its own, the trajectory.
  void feed_core(std::int64_t t_ns, const hal::DetectionList& d, const DepthView& depth,
                 const hal::OdometryMeasurement& om) {
    auto t0 = Clock::now();
    live::CoreFrame cf;
    cf.t_ns = t_ns;
    cf.detections = &d;
    cf.depth = depth;
    cf.odom = om;
    core.track(cf);
    st[kTrack].add(ms_since(t0));
    t0 = Clock::now();
    core.optimize();
    st[kSolve].add(ms_since(t0));
    ++c.frames;
    if (core.last_was_keyframe()) ++c.keyframes;
    last_t_ns = t_ns;
    have_last = true;

    checkpoint::JournalFrame j;
    j.t_ns = t_ns;
    j.odom_valid = om.valid;
    j.odom = om.pose;
    j.detections.assign(d.begin(), d.end());
    journal.add(j);
    journal_depth = journal_depth || depth.valid();

    if (io::thin_if_full(&traj, static_cast<std::size_t>(opt.max_traj))) ++c.decimations;  // bounded
    // As `objslam run`: a frame without a pose of its own (before the first
    // odometry, inside a gap) is not written.
    if (core.pose_valid()) traj.push_back({t_ns, core.pose()});
  }

  /// Detector, odometry and core on one frame; returns how long the
  /// pipeline was busy with it (ns): the wall time, or with --fault the
  /// plan's simulated latency (hal/fault_injection.hpp).
  std::int64_t process(hal::RgbdFrame& f) {
    const auto t_start = Clock::now();
    auto t0 = t_start;
    dets.clear();
    det->detect(f, dets);
    st[kDetect].add(ms_since(t0));

    t0 = Clock::now();
    const hal::OdometryMeasurement om = odometry_of(f);
    st[kOdom].add(ms_since(t0));
    feed_core(f.t_ns, dets, f.depth, om);
    if (!plan.empty()) return faulty_det ? faulty_det->last_latency_ns() : 0;
    return static_cast<std::int64_t>(ms_since(t_start) * 1e6);
  }

  /// What to do with a delivered frame before any work on it.
  bool accept(const hal::RgbdFrame& f) {
    if (have_last && f.t_ns == last_t_ns) return ++c.duplicates, false;
    if (have_last && f.t_ns < last_t_ns) return ++c.out_of_order, false;
    // A frame that arrived while the previous one was still in the detector
    // or the core is stale: dropping it keeps the loop at the camera's pace.
    if (realtime && f.t_ns < busy_until_ns) return ++c.dropped_late, false;
    return true;
  }

  /// The frame loop; returns the exit status.
  int run() {
    int status = 0;
    while (!g_stop && (opt.max_frames == 0 || c.frames < static_cast<std::uint64_t>(opt.max_frames))) {
      const auto t0 = Clock::now();
      const bool got = cam->read(frame);
      st[kRead].add(ms_since(t0));
      if (!got) {
        if (cam->at_end()) break;  // end of the video or sequence
        ++c.camera_empty_reads;
        if (opt.stall_limit > 0 && ++idle_reads > static_cast<std::uint64_t>(opt.stall_limit)) {
          std::fprintf(stderr, "objslam-live: camera delivers no frames; stopping\n");
          status = 2;
          break;
        }
        // A device's read() waits for a frame itself; this pause keeps a
        // source that returns at once (a stalled file) from spinning.
        ::usleep(1000);
        continue;
      }
      // A signal during the read: the frame is left to a resumed run (it is
      // not in the journal), so that a stop lands between two frames.
      if (g_stop) break;
      if (idle_reads > 0) ++c.camera_stalls;  // the camera came back
      idle_reads = 0;
      ++c.frames_read;
      if (check_offset) {  // a resumed device run: its clock may have restarted
        check_offset = false;
        if (frame.t_ns <= last_t_ns) {
          t_offset_ns = last_t_ns + 1000000 - frame.t_ns;
          std::fprintf(stderr, "objslam-live: warning: the camera's clock is behind the checkpoint; times shifted by %" PRId64 " ns\n",
                       t_offset_ns);
        }
      }
      frame.t_ns += t_offset_ns;
      if (!accept(frame)) continue;
      if (!prepare(frame)) return 1;
      const std::int64_t busy_ns = process(frame);
      busy_until_ns = frame.t_ns + busy_ns;
      if (opt.checkpoint_every > 0 &&
          ((core.last_was_keyframe() && c.keyframes % static_cast<std::uint64_t>(opt.checkpoint_every) == 0) ||
           journal.pending_frames() >= kMaxPendingFrames)) {
        if (!checkpoint()) status = 1;
      } else if (c.frames % static_cast<std::uint64_t>(opt.save_every) == 0 && !save()) {
        status = 1;
      }
    }
    if (g_stop) ++c.signals;
    // The checkpoint holds the core as the frames left it: a resumed run
    // replays those frames and goes on, and finish() runs once, at its end.
    if (opt.checkpoint_every > 0 && !checkpoint()) status = 1;
    if (core_ready) core.finish();
    if (!save()) status = 1;
    return status;
  }
  /// A checkpoint also after this many frames without the keyframes that
  /// would trigger one (a held camera makes few), bounding the journal held
  /// in memory.
  static constexpr std::uint64_t kMaxPendingFrames = 1000;

  /// --resume: the core rebuilt from the journal in DIR/checkpoint; false
  /// (exit 1) with the reason printed.
  bool resume() {
    const std::string mpath = journal.manifest_path();
    io::Diagnostics diag;
    checkpoint::Manifest m;
    std::vector<checkpoint::JournalFrame> frames;
    std::string bad;
    if (!journal.load(&m, &frames, diag)) {
      diag.print(stderr);
      return false;
    }
    live::LiveCounters restored;
    if (!live::from_counts(m.counts, &restored, &bad)) {
      std::fprintf(stderr, "objslam-live: %s: unknown counter %s\n", mpath.c_str(), bad.c_str());
      return false;
    }
    if (m.camera != opt.camera_arg) {
      std::fprintf(stderr, "objslam-live: %s: the checkpoint is of --camera %s, not %s\n", mpath.c_str(),
                   m.camera.c_str(), opt.camera_arg.c_str());
      return false;
    }
    if (m.depth && !is_file) {
      // The journal has no depth images and a device cannot be read again.
      std::fprintf(stderr, "objslam-live: %s: a run with depth from a live camera cannot be resumed exactly\n",
                   mpath.c_str());
      return false;
    }
    opt.K = m.K;
    opt.have_K = true;
    if (!start_core(m.depth)) return false;
    // A file is read again up to the last journalled frame, for the depth of
    // the journalled frames and the visual odometry's state; the detector is
    // not run again (the journal has its output).
    std::size_t k = 0;
    hal::DetectionList d;
    while (k < frames.size()) {
      const checkpoint::JournalFrame& j = frames[k];
      DepthView depth;
      if (is_file) {
        if (!inner_cam->read(frame)) {
          std::fprintf(stderr, "objslam-live: --resume: %s ends before the checkpoint's frame t=%" PRId64 " ns\n",
                       opt.camera_arg.c_str(), j.t_ns);
          return false;
        }
        if (frame.t_ns < j.t_ns) continue;  // not processed by the interrupted run
        if (frame.t_ns > j.t_ns) {
          std::fprintf(stderr, "objslam-live: --resume: %s has no frame at t=%" PRId64 " ns (the checkpoint's)\n",
                       opt.camera_arg.c_str(), j.t_ns);
          return false;
        }
        prepare(frame);
        depth = frame.depth;
        if (odom_is_vo) {  // the VO's keyframe and velocity, as the first run left them
          hal::OdometryMeasurement om;
          vo.update(frame, om);
          if (om.valid != j.odom_valid || (om.valid && (om.pose.R != j.odom.R || om.pose.t != j.odom.t))) ++vo_mismatch;
        }
      }
      d.clear();
      for (const Detection& x : j.detections) d.push_back(x);
      hal::OdometryMeasurement om;
      om.t_ns = j.t_ns;
      om.valid = j.odom_valid;
      om.pose = j.odom;
      feed_core(j.t_ns, d, depth, om);
      ++k;
    }
    replayed = frames.size();
    journal.discard_pending();  // those frames are in the journal already
    journal_depth = m.depth;
    if (vo_mismatch)
      std::fprintf(stderr, "objslam-live: warning: --resume: the visual odometry differed from the journal on %llu frames\n",
                   static_cast<unsigned long long>(vo_mismatch));
    if (core.fingerprint() != m.fingerprint) {
      std::fprintf(stderr,
                   "objslam-live: %s: replaying the journal did not rebuild the checkpointed map (fingerprint "
                   "%016llx, checkpoint %016llx): a different source, build or options\n",
                   mpath.c_str(), static_cast<unsigned long long>(core.fingerprint()),
                   static_cast<unsigned long long>(m.fingerprint));
      return false;
    }
    c = restored;  // the counts of the interrupted run go on
    ++c.resumes;
    last_t_ns = m.last_t_ns;
    have_last = !frames.empty() || have_last;
    check_offset = !is_file;
    std::fprintf(stderr, "objslam-live: resumed from %s: %zu frames replayed, %zu landmarks\n", mpath.c_str(),
                 frames.size(), core.landmarks());
    return true;
  }

  void report() const {
    const auto cs = cam->stats();
    std::fprintf(stderr,
                 "objslam-live: %llu frames%s; camera dropped %llu (sequence) %llu (timestamp), restarts %llu; "
                 "%zu landmarks; outputs in %s\n",
                 static_cast<unsigned long long>(c.frames), g_stop ? " (signal)" : "",
                 static_cast<unsigned long long>(cs.dropped_sequence),
                 static_cast<unsigned long long>(cs.dropped_timestamp), static_cast<unsigned long long>(cs.restarts),
                 core.landmarks(), opt.out_dir.c_str());
    std::fprintf(stderr,
                 "  odometry %s: %llu frames without (%llu stale); skipped %llu duplicate, %llu out of order, "
                 "%llu late; camera stalls %llu (%llu empty reads); checkpoints %llu\n",
                 odometry_name(), static_cast<unsigned long long>(c.no_odometry),
                 static_cast<unsigned long long>(c.odometry_stale), static_cast<unsigned long long>(c.duplicates),
                 static_cast<unsigned long long>(c.out_of_order), static_cast<unsigned long long>(c.dropped_late),
                 static_cast<unsigned long long>(c.camera_stalls), static_cast<unsigned long long>(c.camera_empty_reads),
                 static_cast<unsigned long long>(c.checkpoints));
    for (const auto& s : st) {
      if (s.name == std::string("odometry") && !odom) continue;  // no source: nothing was timed
      std::fprintf(stderr, "  %-9s mean %.2f ms  max %.2f ms\n", s.name,
                   s.n ? s.sum_ms / static_cast<double>(s.n) : 0.0, s.max_ms);
    }
  }
};

/// Opens the camera (`live.inner_cam`, started); false with `status` set
/// (1 bad argument, 2 no camera).
bool open_camera(Live& live, int& status) {
  const Options& opt = live.opt;
  status = 2;
  if (opt.camera_arg == "libcamera") {
#if defined(OBJSLAM_HAVE_LIBCAMERA)
    LibcameraOptions o;
    if (opt.have_K) o.intrinsics = opt.K;
    live.inner_cam = started(std::make_unique<LibcameraCamera>(o));
    return live.inner_cam != nullptr;
#else
    std::fprintf(stderr, "objslam-live: no camera: built without libcamera\n");
    return false;
#endif
  }
  if (opt.camera_arg.rfind("dataset:", 0) == 0) {
    auto src = std::make_unique<DatasetSource>();
    sim::LoadOptions lo;
    lo.require_detections = opt.model.empty();  // its detections are the detector
    src->ds = sim::load_dataset(opt.camera_arg.substr(8), lo, src->diag);
    src->diag.print(stderr);
    if (!src->ds.ok) {
      status = 1;
      return false;
    }
    src->diag.clear();  // from here on: the replay's skipped frames, printed at the end
    live.inner_cam =
        std::make_unique<sim::ReplayCamera>(src->ds, src->ds.has_images ? &src->loader : nullptr, src->diag);
    live.dataset = std::move(src);
    live.is_file = true;
    return live.inner_cam->start() == 0;
  }
  VideoCameraOptions o;
  if (opt.camera_arg.rfind("video:", 0) == 0) {
    o.path = opt.camera_arg.substr(6);
    live.is_file = true;
  } else {
    char* end = nullptr;
    const long idx = std::strtol(opt.camera_arg.c_str(), &end, 10);
    if (!end || *end || idx < 0) {
      status = usage("--camera must be libcamera, video:PATH, dataset:DIR or an index");
      return false;
    }
    o.index = static_cast<int>(idx);
  }
  if (opt.have_K) o.intrinsics = opt.K;
  live.inner_cam = started(std::make_unique<VideoCamera>(o));
  return live.inner_cam != nullptr;
}

/// The ONNX detector (`onnx` set), a dataset's detections, or without
/// either the stub; false when the model does not load.
bool open_detector(Live& live) {
  const Options& opt = live.opt;
  if (opt.model.empty()) {
    if (live.dataset) {
      live.inner_det = std::make_unique<sim::ReplayDetector>(live.dataset->ds);
      return true;
    }
    std::fprintf(stderr, "objslam-live: warning: no --model: running without detections\n");
    live.inner_det = std::make_unique<hal::StubDetector>();
    return true;
  }
  OnnxDetectorOptions o;
  o.model_path = opt.model;
  o.classes_path = opt.classes;
  o.net_width = opt.net_w;
  o.net_height = opt.net_h;
  auto d = std::make_unique<OnnxDetector>(o);
  io::Diagnostics diag;
  if (!d->load(diag)) {
    diag.print(stderr);
    return false;
  }
  live.onnx = d.get();
  live.inner_det = std::move(d);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  auto live = std::make_unique<Live>();
  Live& L = *live;
  const int bad = parse_options(argc, argv, L.opt);
  if (bad >= 0) return bad;
  std::string err;
  if (!hal::parse_fault_plan(L.opt.fault, &L.plan, &err)) return usage(("--fault: " + err).c_str());
  int status = 0;
  if (!open_camera(L, status)) return status;
  if (!open_detector(L)) return 1;
  L.cam = L.inner_cam.get();
  L.det = L.inner_det.get();
  if (!L.plan.empty()) {
    L.faulty_cam = std::make_unique<hal::FaultyCamera>(*L.inner_cam, L.plan);
    L.faulty_det = std::make_unique<hal::FaultyDetector>(*L.inner_det, L.plan);
    L.cam = L.faulty_cam.get();
    L.det = L.faulty_det.get();
  }
  // A device delivers in real time whatever the program does; a file only
  // when asked (--realtime), so that a file run is reproducible by default.
  L.realtime = L.opt.realtime || !L.is_file;

  const std::string& out_dir = L.opt.out_dir;
  if (::mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "objslam-live: %s: cannot create: %s\n", out_dir.c_str(), std::strerror(errno));
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  L.traj.reserve(static_cast<std::size_t>(L.opt.max_traj));
  L.journal = checkpoint::Journal(L.ckpt_dir());
  if (!L.opt.resume_dir.empty() && !L.resume()) return 1;
  std::fprintf(stderr, "objslam-live: camera %s, detector %s, odometry %s, core %s\n", L.cam->name(), L.det->name(),
               L.core_ready ? L.odometry_name() : "(chosen at the first frame)", L.core.description());
  status = L.run();
  if (!L.core_ready && status == 1) return status;
  if (L.dataset) L.dataset->diag.print(stderr);
  L.report();
  L.cam->stop();
  return status;
}
