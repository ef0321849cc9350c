// objslam run --dataset DIR --out OUT [options]
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/sim/command.hpp"
#include "objslam/sim/eval.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/plot.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::sim {
namespace {

void usage() {
  std::printf(
      "usage: objslam run --dataset DIR --out OUT [options]\n"
      "Replays a dataset folder (docs/FORMATS.md) through the pipeline and writes\n"
      "OUT/{map.csv,trajectory.txt,timing.csv,map.ply,summary.json,map_history.csv}.\n\noptions:\n%s",
      run_options_help().c_str());
}

int cmd_run(int argc, char** argv) {
  RunOptions opt;
  opt.progress = ::isatty(1) != 0;
  std::string dataset, out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    }
    if ((a == "--dataset" || a == "--out") && i + 1 < argc) {
      (a == "--dataset" ? dataset : out) = argv[++i];
      continue;
    }
    int used = 0;
    std::string err;
    if (!parse_run_option(argc, argv, i, opt, &used, err)) {
      std::fprintf(stderr, "objslam run: %s\n", err.c_str());
      return 2;
    }
    if (used == 0) {
      std::fprintf(stderr, "objslam run: unknown option '%s'\n", argv[i]);
      usage();
      return 2;
    }
    i += used - 1;
  }
  if (dataset.empty() || out.empty()) {
    usage();
    return 2;
  }
  OpenCvImageLoader loader;
  std::unique_ptr<platform::RgbdOdometry> vo;
  if (opt.odometry == "vo") vo = std::make_unique<platform::RgbdOdometry>();
  Diagnostics diag;
  RunResult res;
  const bool ok = run_dataset(dataset, out, opt, &loader, vo.get(), diag, &res);
  diag.print(stderr);
  if (!ok) {
    std::fprintf(stderr, "objslam run: %s\n", res.error.c_str());
    return 1;
  }
  // A top-down picture of every run: the estimated ellipsoids and
  // trajectory, with the ground-truth boxes and trajectory when the dataset
  // has them (drawn only; nothing of the ground truth enters the run).
  {
    std::vector<GtObject> gt;
    std::vector<EstObject> est;
    Diagnostics quiet;
    read_map_csv(out + "/map.csv", est, quiet);
    read_gt_objects(dataset + "/objects.csv", gt, quiet);
    TopDownMap m = make_top_down(gt, est);
    m.title = "objslam run: " + dataset;
    PlotPolyline traj;
    traj.name = "estimated trajectory";
    for (const auto& row : res.trajectory) traj.xyz.push_back(row.T_w_c.t);
    std::vector<TimedPose> gtt;
    if (read_tum_trajectory(dataset + "/groundtruth.txt", gtt, quiet)) {
      PlotPolyline g;
      g.name = "ground-truth trajectory";
      for (const auto& p : gtt) g.xyz.push_back(p.pose.t);
      m.trajectories.push_back(g);
    }
    m.trajectories.push_back(traj);
    std::string err;
    if (!write_top_down_png(out + "/topdown.png", m, &err)) std::fprintf(stderr, "objslam run: topdown.png: %s\n", err.c_str());
  }
  if (!opt.quiet)
    std::printf("objslam run: %zu frames, %zu keyframes, %zu landmarks -> %s/{map.csv,trajectory.txt,map.ply,timing.csv,summary.json,topdown.png}\n",
                res.frames, res.keyframes, res.landmarks, out.c_str());
  return 0;
}

CommandRegistrar reg("run", "replay a dataset folder through the pipeline", &cmd_run);

}  // namespace
}  // namespace objslam::sim
