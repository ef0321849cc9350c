// objslam run --dataset DIR|--bag FILE.bag --out OUT [options]
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "command.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/platform/onnx_detector.hpp"
#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/runner.hpp"
#if defined(OBJSLAM_HAVE_ROSBAG)
#include "objslam/sim/rosbag.hpp"
#endif

namespace objslam::apps {
namespace {

using namespace objslam::sim;

void usage() {
  std::printf(
      "usage: objslam run --dataset DIR --out OUT [options]\n"
      "       objslam run --bag FILE.bag --out OUT (--detections FILE.csv | --model M.onnx --classes C) [options]\n"
      "Replays a dataset folder (docs/FORMATS.md) or a TUM RGB-D bag (docs/ROS.md) through the pipeline and\n"
      "writes OUT/{map.csv,trajectory.txt,timing.csv,map.ply,summary.json,map_history.csv}; a bag's /tf\n"
      "ground truth also goes to OUT/groundtruth.txt (objslam eval --run OUT --dataset OUT).\n\noptions:\n%s"
      "  --bag FILE.bag               a TUM RGB-D bag (/camera/rgb/image_color, /camera/depth/image,\n"
      "                               /camera/rgb/camera_info, /tf, /imu) instead of --dataset; --odometry gt\n"
      "                               is the /tf pose of the images' frame_id from /world\n"
      "  --model M.onnx --classes C   detections from the ONNX detector (YOLOv8 layout, docs/PLATFORM.md)\n"
      "                               instead of the detections file\n"
      "  --net-size W,H               the model's input size (default 640,640)\n",
      apps::run_options_help().c_str());
}

/// What `objslam run` reads besides the run options.
struct RunCommand {
  std::string dataset, bag, out, model, classes;
  int net_w = 640, net_h = 640;
};

/// The ONNX detector of --model, loaded; null after printing why not.
std::unique_ptr<platform::OnnxDetector> load_detector(const RunCommand& cmd) {
  platform::OnnxDetectorOptions o;
  o.model_path = cmd.model;
  o.classes_path = cmd.classes;
  o.net_width = cmd.net_w;
  o.net_height = cmd.net_h;
  auto d = std::make_unique<platform::OnnxDetector>(o);
  Diagnostics diag;
  if (!d->load(diag)) {
    diag.print(stderr);
    std::fprintf(stderr, "objslam run: cannot load the detector %s\n", cmd.model.c_str());
    return nullptr;
  }
  return d;
}

#if defined(OBJSLAM_HAVE_ROSBAG)
/// The bag's run: read it, replay it, write its ground truth for eval. Exit code.
int run_bag(const RunCommand& cmd, const RunOptions& opt, const RunBackends& given, Diagnostics& diag,
            RunResult* res) {
  // A TUM bag carries no odometry of its own: the ground truth (/tf) or VO.
  if (opt.odometry == OdometryInput::kFile) {
    std::fprintf(stderr, "objslam run: a bag has no odometry.txt: use --odometry gt (its /tf) or vo\n");
    return 2;
  }
  BagReadOptions bo;
  bo.camera = opt.camera;
  bo.detections = opt.detections;
  bo.strict = opt.strict;
  bo.require_groundtruth = opt.odometry == OdometryInput::kGroundTruth;
  BagDataset bag;
  if (!bag.open(cmd.bag, bo, diag)) {
    diag.print(stderr);
    std::fprintf(stderr, "objslam run: cannot use bag %s (see the errors above)\n", cmd.bag.c_str());
    return 1;
  }
  RunBackends backends = given;
  backends.images = &bag.images();
  const bool ok = run_loaded(bag.dataset(), cmd.bag, cmd.out, opt, backends, diag, res);
  diag.print(stderr);
  if (!ok) {
    std::fprintf(stderr, "objslam run: %s\n", res->error.c_str());
    return 1;
  }
  if (!bag.dataset().groundtruth.empty()) {
    std::vector<TrajectoryRow> gt;
    for (const auto& p : bag.dataset().groundtruth) gt.push_back(TrajectoryRow{p.t_ns, p.pose});
    Diagnostics wd;
    if (!write_trajectory(cmd.out + "/groundtruth.txt", gt, wd)) {
      std::fprintf(stderr, "objslam run: %s\n", wd.items().back().str().c_str());
      return 1;
    }
  }
  return 0;
}
#endif

int cmd_run(int argc, char** argv) {
  RunOptions opt;
  opt.progress = ::isatty(1) != 0;
  RunCommand cmd;
  cli::Parser p("objslam run");
  p.text("--dataset", &cmd.dataset)
      .text("--bag", &cmd.bag)
      .text("--out", &cmd.out)
      .text("--model", &cmd.model)
      .text("--classes", &cmd.classes)
      .value("--net-size", [&cmd](const std::string& v, std::string* why) {
        char tail;
        return (std::sscanf(v.c_str(), "%d,%d%c", &cmd.net_w, &cmd.net_h, &tail) == 2 && cmd.net_w > 0 &&
                cmd.net_h > 0) ||
               (*why = "must be W,H (positive)", false);
      });
  apps::add_run_options(p, &opt);
  const int parsed = p.parse_command(argc, argv, usage);
  if (parsed >= 0) return parsed;
  if (cmd.dataset.empty() == cmd.bag.empty() || cmd.out.empty()) {
    std::fprintf(stderr, "objslam run: give --out and one of --dataset DIR, --bag FILE.bag\n");
    usage();
    return 2;
  }
  if (cmd.model.empty() != cmd.classes.empty()) {
    std::fprintf(stderr, "objslam run: --model and --classes go together\n");
    return 2;
  }
  if (!cmd.bag.empty() && cmd.model.empty() && opt.detections.empty()) {
    std::fprintf(stderr,
                 "objslam run: a TUM bag has no detections: give --detections FILE.csv or --model M.onnx --classes C\n");
    return 2;
  }
  OpenCvImageLoader loader;
  std::unique_ptr<platform::RgbdOdometry> vo;
  if (opt.odometry == OdometryInput::kVisual) vo = std::make_unique<platform::RgbdOdometry>();
  std::unique_ptr<platform::OnnxDetector> detector;
  if (!cmd.model.empty() && !(detector = load_detector(cmd))) return 1;
  RunBackends backends;
  backends.images = &loader;
  backends.odometry = vo.get();
  backends.detector = detector.get();
  Diagnostics diag;
  RunResult res;
  std::string gt_dir = cmd.dataset;  // where the top-down picture finds the ground truth
  if (!cmd.bag.empty()) {
#if defined(OBJSLAM_HAVE_ROSBAG)
    const int code = run_bag(cmd, opt, backends, diag, &res);
    if (code != 0) return code;
    gt_dir = cmd.out;
#else
    std::fprintf(stderr,
                 "objslam run: --bag: this build has no ROS bag support (install librosbag-dev, libsensor-msgs-dev,\n"
                 "libtf2-msgs-dev: tools/setup.sh, then reconfigure)\n");
    return 1;
#endif
  } else {
    LoadOptions lo;
    lo.camera = opt.camera;
    lo.strict = opt.strict;
    if (!opt.detections.empty()) lo.detections = opt.detections;
    // With a detector the detections file is not read (and need not exist).
    lo.require_detections = !detector;
    const Dataset ds = load_dataset(cmd.dataset, lo, diag);
    const bool ok = ds.ok && run_loaded(ds, cmd.dataset, cmd.out, opt, backends, diag, &res);
    diag.print(stderr);
    if (!ok) {
      std::fprintf(stderr, "objslam run: %s\n",
                   ds.ok ? res.error.c_str() : ("cannot use dataset " + cmd.dataset + " (see the errors above)").c_str());
      return 1;
    }
  }
  // A top-down picture of every run: the estimated ellipsoids and
  // trajectory, with the ground-truth boxes and trajectory when the dataset
  // has them (drawn only; nothing of the ground truth enters the run).
  const std::string& source = cmd.bag.empty() ? cmd.dataset : cmd.bag;
  Diagnostics plot_diag;
  plot_run_top_down(cmd.out + "/topdown.png", "objslam run: " + source, gt_dir, cmd.out, res.trajectory, nullptr,
                    plot_diag);
  plot_diag.print(stderr);
  if (!opt.quiet)
    std::printf("objslam run: %zu frames, %zu keyframes, %zu landmarks -> %s/{map.csv,trajectory.txt,map.ply,timing.csv,summary.json,topdown.png}\n",
                res.frames, res.keyframes, res.landmarks, cmd.out.c_str());
  return 0;
}

CommandRegistrar reg("run", "replay a dataset folder or a TUM bag through the pipeline", &cmd_run);

}  // namespace
}  // namespace objslam::apps
