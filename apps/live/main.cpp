// objslam-live: camera -> detector -> odometry -> core, headless.
//
//   objslam-live --camera libcamera|video:PATH|INDEX [--model M.onnx --classes C.names]
//                [--out DIR] [--frames N] [--intrinsics fx,fy,cx,cy] [--save-every N]
//                [--net-size W,H] [--max-trajectory N]
//
// Writes DIR/trajectory.txt and DIR/map.csv (the files of `objslam run`, by
// the same writers in io/, so `objslam eval` reads a live run) and
// DIR/stats.txt every --save-every frames and on exit (end of stream,
// --frames reached, SIGINT or SIGTERM), each atomically (temp file, fsync,
// rename). Memory is bounded: the camera, detector and core buffers are
// allocated at start; the trajectory keeps at most --max-trajectory poses
// (when full, every second one is dropped and the decimation counted).
// Exit status: 0 normal end; 1 bad arguments / model or output failure;
// 2 no camera (e.g. -ENODEV: "no camera found").
#include <signal.h>
#include <sys/stat.h>

#include <cerrno>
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
#include "objslam/apps/cli.hpp"
#include "objslam/hal/stub.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/platform/onnx_detector.hpp"
#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/platform/video_camera.hpp"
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
               "usage: objslam-live --camera libcamera|video:PATH|INDEX [--model M.onnx --classes C.names]\n"
               "                    [--out DIR] [--frames N] [--intrinsics fx,fy,cx,cy] [--save-every N]\n"
               "                    [--net-size W,H] [--max-trajectory N]\n");
  return 1;
}

struct Options {
  std::string camera_arg, model, classes, out_dir = "objslam_live_out";
  long max_frames = 0, save_every = 30, max_traj = 100000;
  int net_w = 640, net_h = 640;
  Intrinsics K;
  bool have_K = false;
};

/// -1 when the options are good, else the exit status.
int parse_options(int argc, char** argv, Options& o) {
  cli::Parser p("objslam-live");
  p.text("--camera", &o.camera_arg)
      .text("--model", &o.model)
      .text("--classes", &o.classes)
      .text("--out", &o.out_dir)
      .value("--frames", cli::integer(&o.max_frames, 0, LONG_MAX, "must be >= 0"))
      .value("--save-every", cli::integer(&o.save_every, 1, LONG_MAX, "must be >= 1"))
      .value("--max-trajectory", cli::integer(&o.max_traj, 2, LONG_MAX, "must be >= 2"))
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

/// Started camera, or null with `status` set (1 bad argument, 2 no camera).
std::unique_ptr<hal::Camera> open_camera(const Options& opt, bool& is_file, int& status) {
  status = 2;
  if (opt.camera_arg == "libcamera") {
#if defined(OBJSLAM_HAVE_LIBCAMERA)
    LibcameraOptions o;
    if (opt.have_K) o.intrinsics = opt.K;
    return started(std::make_unique<LibcameraCamera>(o));
#else
    std::fprintf(stderr, "objslam-live: no camera: built without libcamera\n");
    return nullptr;
#endif
  }
  VideoCameraOptions o;
  if (opt.camera_arg.rfind("video:", 0) == 0) {
    o.path = opt.camera_arg.substr(6);
    is_file = true;
  } else {
    char* end = nullptr;
    const long idx = std::strtol(opt.camera_arg.c_str(), &end, 10);
    if (!end || *end || idx < 0) {
      status = usage("--camera must be libcamera, video:PATH or an index");
      return nullptr;
    }
    o.index = static_cast<int>(idx);
  }
  if (opt.have_K) o.intrinsics = opt.K;
  return started(std::make_unique<VideoCamera>(o));
}

/// The ONNX detector (`onnx` set) or, without --model, the stub; null when
/// the model does not load.
std::unique_ptr<hal::Detector> open_detector(const Options& opt, OnnxDetector*& onnx) {
  onnx = nullptr;
  if (opt.model.empty()) {
    std::fprintf(stderr, "objslam-live: warning: no --model: running without detections\n");
    return std::make_unique<hal::StubDetector>();
  }
  OnnxDetectorOptions o;
  o.model_path = opt.model;
  o.classes_path = opt.classes;
  o.net_width = opt.net_w;
  o.net_height = opt.net_h;
  auto d = std::make_unique<OnnxDetector>(o);
  io::Diagnostics diag;
  if (d->load(diag) != 0) {
    diag.print(stderr);
    return nullptr;
  }
  onnx = d.get();
  return d;
}

enum { kRead, kDetect, kOdom, kTrack, kSolve, kStages };

std::string stats_text(const StageTimer* st, int n_st, const hal::CameraStats& cs, std::uint64_t frames,
                       std::uint64_t det_overflow, std::uint64_t decimations, std::size_t landmarks,
                       const char* core) {
  char buf[256];
  std::string s;
  std::snprintf(buf, sizeof buf, "core %s\nframes %llu\nlandmarks %zu\n", core,
                static_cast<unsigned long long>(frames), landmarks);
  s += buf;
  std::snprintf(buf, sizeof buf, "camera delivered %llu dropped_sequence %llu dropped_timestamp %llu restarts %llu\n",
                static_cast<unsigned long long>(cs.delivered), static_cast<unsigned long long>(cs.dropped_sequence),
                static_cast<unsigned long long>(cs.dropped_timestamp), static_cast<unsigned long long>(cs.restarts));
  s += buf;
  std::snprintf(buf, sizeof buf, "detections_overflow %llu trajectory_decimations %llu\n",
                static_cast<unsigned long long>(det_overflow), static_cast<unsigned long long>(decimations));
  s += buf;
  for (int i = 0; i < n_st; ++i) {
    std::snprintf(buf, sizeof buf, "stage %-10s n %llu mean_ms %.3f max_ms %.3f\n", st[i].name,
                  static_cast<unsigned long long>(st[i].n),
                  st[i].n ? st[i].sum_ms / static_cast<double>(st[i].n) : 0.0, st[i].max_ms);
    s += buf;
  }
  return s;
}

/// The running program: devices, core, bounded trajectory, timers.
struct Live {
  Options opt;
  std::unique_ptr<hal::Camera> cam;
  std::unique_ptr<hal::Detector> det;
  OnnxDetector* onnx = nullptr;
  bool is_file = false;
  RgbdOdometry vo;
  live::CoreBridge core;
  bool core_ready = false;
  bool core_failed = false;  ///< the core did not start: exit 1 at once
  std::vector<io::TrajectoryRow> traj;
  std::uint64_t decimations = 0, frames = 0, idle_reads = 0;
  StageTimer st[kStages] = {{"read"}, {"detect"}, {"odometry"}, {"track"}, {"solve"}};
  hal::RgbdFrame frame;
  hal::DetectionList dets;

  bool save() {
    std::string err;
    const std::string& d = opt.out_dir;
    const bool ok =
        io::write_trajectory(d + "/trajectory.txt", traj, &err) && core.write_map(d + "/map.csv", &err) &&
        io::write_file_atomic(d + "/stats.txt",
                              stats_text(st, kStages, cam->stats(), frames, onnx ? onnx->overflow() : 0, decimations,
                                         core.landmarks(), core.description()),
                              &err);
    if (!ok) std::fprintf(stderr, "objslam-live: %s\n", err.c_str());
    return ok;
  }

  /// Calibration guess and core start on the first frame; false (exit 1)
  /// when the core cannot start.
  bool prepare(hal::RgbdFrame& f) {
    Intrinsics& K = opt.K;
    if (!opt.have_K || f.intrinsics.fx <= 0) {
      // No calibration given: a generic guess (about 60 degrees field of view).
      K.fx = K.fy = 0.9 * f.colour.width;
      K.cx = 0.5 * f.colour.width;
      K.cy = 0.5 * f.colour.height;
      if (!opt.have_K) std::fprintf(stderr, "objslam-live: warning: no --intrinsics, guessing fx=fy=%.1f\n", K.fx);
      opt.have_K = true;
    }
    if (f.intrinsics.fx <= 0) {
      f.intrinsics.fx = K.fx;
      f.intrinsics.fy = K.fy;
      f.intrinsics.cx = K.cx;
      f.intrinsics.cy = K.cy;
    }
    if (core_ready) return true;
    std::string err;
    // Odometry comes from the RGB-D VO; a monocular camera has none, and the
    // map is then built with the camera held.
    if (!f.depth.valid())
      std::fprintf(stderr, "objslam-live: warning: no odometry (monocular): the map is built with the camera held fixed\n");
    if (!core.init(f.intrinsics, f.depth.valid(), &err)) {
      std::fprintf(stderr, "objslam-live: %s\n", err.c_str());
      return false;
    }
    core_ready = true;
    return true;
  }

  /// Detector, odometry and core on one frame; the pose joins the trajectory
  /// when the core has one for this frame.
  void process(hal::RgbdFrame& f) {
    auto t0 = Clock::now();
    dets.clear();
    det->detect(f, dets);
    st[kDetect].add(ms_since(t0));

    t0 = Clock::now();
    live::CoreFrame cf;
    cf.t_ns = f.t_ns;
    cf.detections = &dets;
    cf.depth = f.depth;
    cf.odom.t_ns = f.t_ns;
    if (f.depth.valid()) vo.update(f, cf.odom);  // monocular: odometry invalid (lost)
    st[kOdom].add(ms_since(t0));

    t0 = Clock::now();
    core.track(cf);
    st[kTrack].add(ms_since(t0));
    t0 = Clock::now();
    core.optimise();
    st[kSolve].add(ms_since(t0));

    if (traj.size() >= static_cast<std::size_t>(opt.max_traj)) {  // bounded: keep every second pose
      std::size_t k = 0;
      for (std::size_t i = 0; i < traj.size(); i += 2) traj[k++] = traj[i];
      traj.resize(k);
      ++decimations;
    }
    // As `objslam run`: a frame without a pose of its own (before the first
    // odometry, inside a gap) is not written.
    if (core.pose_valid()) traj.push_back({f.t_ns, core.pose()});
  }

  /// The frame loop; returns the exit status.
  int run() {
    int status = 0;
    while (!g_stop && (opt.max_frames == 0 || frames < static_cast<std::uint64_t>(opt.max_frames))) {
      const auto t0 = Clock::now();
      const bool got = cam->read(frame);
      st[kRead].add(ms_since(t0));
      if (!got) {
        if (is_file) break;  // end of the video
        if (++idle_reads > 50) {
          std::fprintf(stderr, "objslam-live: camera delivers no frames; stopping\n");
          status = 2;
          break;
        }
        continue;
      }
      idle_reads = 0;
      if (!prepare(frame)) {
        core_failed = true;
        return 1;
      }
      process(frame);
      ++frames;
      if (frames % static_cast<std::uint64_t>(opt.save_every) == 0 && !save()) status = 1;
    }
    if (core_ready) core.finish();
    if (!save()) status = 1;
    return status;
  }

  void report() const {
    const auto cs = cam->stats();
    std::fprintf(stderr,
                 "objslam-live: %llu frames%s; camera dropped %llu (sequence) %llu (timestamp), restarts %llu; "
                 "%zu landmarks; outputs in %s\n",
                 static_cast<unsigned long long>(frames), g_stop ? " (signal)" : "",
                 static_cast<unsigned long long>(cs.dropped_sequence),
                 static_cast<unsigned long long>(cs.dropped_timestamp), static_cast<unsigned long long>(cs.restarts),
                 core.landmarks(), opt.out_dir.c_str());
    for (const auto& s : st)
      std::fprintf(stderr, "  %-9s mean %.2f ms  max %.2f ms\n", s.name,
                   s.n ? s.sum_ms / static_cast<double>(s.n) : 0.0, s.max_ms);
  }
};

}  // namespace

int main(int argc, char** argv) {
  auto live = std::make_unique<Live>();
  const int bad = parse_options(argc, argv, live->opt);
  if (bad >= 0) return bad;
  int status = 0;
  live->cam = open_camera(live->opt, live->is_file, status);
  if (!live->cam) return status;
  live->det = open_detector(live->opt, live->onnx);
  if (!live->det) return 1;

  const std::string& out_dir = live->opt.out_dir;
  if (::mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "objslam-live: %s: cannot create: %s\n", out_dir.c_str(), std::strerror(errno));
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  live->traj.reserve(static_cast<std::size_t>(live->opt.max_traj));
  std::fprintf(stderr, "objslam-live: camera %s, detector %s, odometry %s, core %s\n", live->cam->name(),
               live->det->name(), live->vo.name(), live->core.description());
  status = live->run();
  if (live->core_failed) return status;
  live->report();
  live->cam->stop();
  return status;
}
