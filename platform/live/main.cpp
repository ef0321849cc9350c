// objslam-live: camera -> detector -> odometry -> core, headless.
//
//   objslam-live --camera libcamera|video:PATH|INDEX [--model M.onnx --classes C.names]
//                [--out DIR] [--frames N] [--intrinsics fx,fy,cx,cy] [--save-every N]
//                [--net-size W,H] [--max-trajectory N]
//
// Writes DIR/trajectory.txt (TUM), DIR/map.csv and DIR/stats.txt every
// --save-every frames and on exit (end of stream, --frames reached, SIGINT
// or SIGTERM), each atomically (temp file + rename). Memory is bounded: the
// camera, detector and core buffers are allocated at start; the trajectory
// keeps at most --max-trajectory poses (when full, every second one is
// dropped and the decimation counted).
// Exit status: 0 normal end; 1 bad arguments / model or output failure;
// 2 no camera (e.g. -ENODEV: "no camera found").
#include <signal.h>
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core_bridge.hpp"
#include "objslam/hal/stub.hpp"
#include "objslam/platform/onnx_detector.hpp"
#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/platform/trajectory_eval.hpp"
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

bool write_stats(const std::string& path, const StageTimer* st, int n_st, const hal::CameraStats& cs,
                 std::uint64_t frames, std::uint64_t det_overflow, std::uint64_t decimations, std::size_t landmarks,
                 const char* core, std::string* err) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) {
    *err = tmp + ": cannot write: " + std::strerror(errno);
    return false;
  }
  std::fprintf(f, "core %s\nframes %llu\nlandmarks %zu\n", core, static_cast<unsigned long long>(frames), landmarks);
  std::fprintf(f, "camera delivered %llu dropped_sequence %llu dropped_timestamp %llu restarts %llu\n",
               static_cast<unsigned long long>(cs.delivered), static_cast<unsigned long long>(cs.dropped_sequence),
               static_cast<unsigned long long>(cs.dropped_timestamp), static_cast<unsigned long long>(cs.restarts));
  std::fprintf(f, "detections_overflow %llu trajectory_decimations %llu\n",
               static_cast<unsigned long long>(det_overflow), static_cast<unsigned long long>(decimations));
  for (int i = 0; i < n_st; ++i)
    std::fprintf(f, "stage %-10s n %llu mean_ms %.3f max_ms %.3f\n", st[i].name,
                 static_cast<unsigned long long>(st[i].n), st[i].n ? st[i].sum_ms / static_cast<double>(st[i].n) : 0.0,
                 st[i].max_ms);
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    *err = path + ": write/rename failed";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string camera_arg, model, classes, out_dir = "objslam_live_out";
  long max_frames = 0, save_every = 30, max_traj = 100000;
  int net_w = 640, net_h = 640;
  Intrinsics K;
  bool have_K = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--camera" && has) camera_arg = argv[++i];
    else if (a == "--model" && has) model = argv[++i];
    else if (a == "--classes" && has) classes = argv[++i];
    else if (a == "--out" && has) out_dir = argv[++i];
    else if (a == "--frames" && has) max_frames = std::atol(argv[++i]);
    else if (a == "--save-every" && has) save_every = std::atol(argv[++i]);
    else if (a == "--max-trajectory" && has) max_traj = std::atol(argv[++i]);
    else if (a == "--net-size" && has) {
      if (std::sscanf(argv[++i], "%d,%d", &net_w, &net_h) != 2) return usage("bad --net-size");
    } else if (a == "--intrinsics" && has) {
      if (std::sscanf(argv[++i], "%lf,%lf,%lf,%lf", &K.fx, &K.fy, &K.cx, &K.cy) != 4) return usage("bad --intrinsics");
      have_K = true;
    } else if (a == "--help" || a == "-h") {
      return usage(nullptr), 0;
    } else {
      return usage(("unknown or incomplete option " + a).c_str());
    }
  }
  if (camera_arg.empty()) return usage("--camera is required");
  if (model.empty() != classes.empty()) return usage("--model and --classes go together");
  if (save_every <= 0 || max_traj < 2 || max_frames < 0) return usage("bad --save-every/--max-trajectory/--frames");

  // Camera.
  std::unique_ptr<hal::Camera> cam;
  bool is_file = false;
  std::string cam_error;
  if (camera_arg == "libcamera") {
#if defined(OBJSLAM_HAVE_LIBCAMERA)
    LibcameraOptions o;
    if (have_K) o.intrinsics = K;
    auto c = std::make_unique<LibcameraCamera>(o);
    const int r = c->start();
    if (r < 0) {
      std::fprintf(stderr, "objslam-live: no camera: %s (%s)\n", c->last_error().c_str(), std::strerror(-r));
      return 2;
    }
    cam = std::move(c);
#else
    std::fprintf(stderr, "objslam-live: no camera: built without libcamera\n");
    return 2;
#endif
  } else {
    VideoCameraOptions o;
    if (camera_arg.rfind("video:", 0) == 0) {
      o.path = camera_arg.substr(6);
      is_file = true;
    } else {
      char* end = nullptr;
      const long idx = std::strtol(camera_arg.c_str(), &end, 10);
      if (!end || *end || idx < 0) return usage("--camera must be libcamera, video:PATH or an index");
      o.index = static_cast<int>(idx);
    }
    if (have_K) o.intrinsics = K;
    auto c = std::make_unique<VideoCamera>(o);
    const int r = c->start();
    if (r < 0) {
      std::fprintf(stderr, "objslam-live: no camera: %s (%s)\n", c->last_error().c_str(), std::strerror(-r));
      return 2;
    }
    cam = std::move(c);
  }

  // Detector.
  std::unique_ptr<hal::Detector> det;
  OnnxDetector* onnx = nullptr;
  if (!model.empty()) {
    OnnxDetectorOptions o;
    o.model_path = model;
    o.classes_path = classes;
    o.net_width = net_w;
    o.net_height = net_h;
    auto d = std::make_unique<OnnxDetector>(o);
    if (d->load() != 0) {
      std::fprintf(stderr, "objslam-live: %s\n", d->error().c_str());
      return 1;
    }
    onnx = d.get();
    det = std::move(d);
  } else {
    std::fprintf(stderr, "objslam-live: warning: no --model: running without detections\n");
    det = std::make_unique<hal::StubDetector>();
  }
  RgbdOdometry vo;

  if (::mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "objslam-live: %s: cannot create: %s\n", out_dir.c_str(), std::strerror(errno));
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  live::CoreBridge core;
  bool core_ready = false;
  std::vector<StampedPose> traj;
  traj.reserve(static_cast<std::size_t>(max_traj));
  std::uint64_t decimations = 0, frames = 0, idle_reads = 0;
  enum { kRead, kDetect, kOdom, kTrack, kSolve, kStages };
  StageTimer st[kStages] = {{"read"}, {"detect"}, {"odometry"}, {"track"}, {"solve"}};
  hal::RgbdFrame frame;
  hal::DetectionList dets;
  int status = 0;

  auto save = [&]() {
    std::string err;
    bool ok = write_tum_trajectory(out_dir + "/trajectory.txt", traj, true, &err) &&
              core.write_map(out_dir + "/map.csv", &err) &&
              write_stats(out_dir + "/stats.txt", st, kStages, cam->stats(), frames, onnx ? onnx->overflow() : 0,
                          decimations, core.landmarks(), core.description(), &err);
    if (!ok) std::fprintf(stderr, "objslam-live: %s\n", err.c_str());
    return ok;
  };

  std::fprintf(stderr, "objslam-live: camera %s, detector %s, odometry %s, core %s\n", cam->name(), det->name(),
               vo.name(), core.description());
  while (!g_stop && (max_frames == 0 || frames < static_cast<std::uint64_t>(max_frames))) {
    auto t0 = Clock::now();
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
    if (!have_K || frame.intrinsics.fx <= 0) {
      // No calibration given: a generic guess (about 60 degrees field of view).
      K.fx = K.fy = 0.9 * frame.colour.width;
      K.cx = 0.5 * frame.colour.width;
      K.cy = 0.5 * frame.colour.height;
      if (!have_K) std::fprintf(stderr, "objslam-live: warning: no --intrinsics, guessing fx=fy=%.1f\n", K.fx);
      have_K = true;
    }
    if (frame.intrinsics.fx <= 0) {
      frame.intrinsics.fx = K.fx;
      frame.intrinsics.fy = K.fy;
      frame.intrinsics.cx = K.cx;
      frame.intrinsics.cy = K.cy;
    }
    if (!core_ready) {
      std::string err;
      // Odometry comes from the RGB-D VO; a monocular camera has none, and the
      // map is then built with the camera held.
      if (!frame.depth.valid())
        std::fprintf(stderr, "objslam-live: warning: no odometry (monocular): the map is built with the camera held fixed\n");
      if (!core.init(frame.intrinsics, frame.depth.valid(), &err)) {
        std::fprintf(stderr, "objslam-live: %s\n", err.c_str());
        return 1;
      }
      core_ready = true;
    }
    t0 = Clock::now();
    dets.clear();
    det->detect(frame, dets);
    st[kDetect].add(ms_since(t0));

    t0 = Clock::now();
    live::CoreFrame cf;
    cf.t_ns = frame.t_ns;
    cf.detections = &dets;
    cf.depth = frame.depth;
    cf.odom.t_ns = frame.t_ns;
    if (frame.depth.valid()) vo.update(frame, cf.odom);  // monocular: odometry invalid (lost)
    st[kOdom].add(ms_since(t0));

    t0 = Clock::now();
    core.track(cf);
    st[kTrack].add(ms_since(t0));
    t0 = Clock::now();
    core.optimise();
    st[kSolve].add(ms_since(t0));

    if (traj.size() >= static_cast<std::size_t>(max_traj)) {  // bounded: keep every second pose
      std::size_t k = 0;
      for (std::size_t i = 0; i < traj.size(); i += 2) traj[k++] = traj[i];
      traj.resize(k);
      ++decimations;
    }
    traj.push_back({static_cast<double>(frame.t_ns) * 1e-9, core.pose()});
    ++frames;
    if (frames % static_cast<std::uint64_t>(save_every) == 0 && !save()) status = 1;
  }
  if (core_ready) core.finish();
  if (!save()) status = 1;
  const auto cs = cam->stats();
  std::fprintf(stderr,
               "objslam-live: %llu frames%s; camera dropped %llu (sequence) %llu (timestamp), restarts %llu; "
               "%zu landmarks; outputs in %s\n",
               static_cast<unsigned long long>(frames), g_stop ? " (signal)" : "",
               static_cast<unsigned long long>(cs.dropped_sequence),
               static_cast<unsigned long long>(cs.dropped_timestamp), static_cast<unsigned long long>(cs.restarts),
               core.landmarks(), out_dir.c_str());
  for (const auto& s : st)
    std::fprintf(stderr, "  %-9s mean %.2f ms  max %.2f ms\n", s.name, s.n ? s.sum_ms / static_cast<double>(s.n) : 0.0,
                 s.max_ms);
  cam->stop();
  return status;
}
