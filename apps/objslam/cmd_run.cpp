// objslam run --dataset DIR --out OUT [options]
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "command.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::apps {
namespace {

using namespace objslam::sim;

void usage() {
  std::printf(
      "usage: objslam run --dataset DIR --out OUT [options]\n"
      "Replays a dataset folder (docs/FORMATS.md) through the pipeline and writes\n"
      "OUT/{map.csv,trajectory.txt,timing.csv,map.ply,summary.json,map_history.csv}.\n\noptions:\n%s",
      apps::run_options_help().c_str());
}

int cmd_run(int argc, char** argv) {
  RunOptions opt;
  opt.progress = ::isatty(1) != 0;
  std::string dataset, out;
  cli::Parser p("objslam run");
  p.text("--dataset", &dataset).text("--out", &out);
  apps::add_run_options(p, &opt);
  const int parsed = p.parse_command(argc, argv, usage);
  if (parsed >= 0) return parsed;
  if (dataset.empty() || out.empty()) {
    usage();
    return 2;
  }
  OpenCvImageLoader loader;
  std::unique_ptr<platform::RgbdOdometry> vo;
  if (opt.odometry == OdometryInput::kVisual) vo = std::make_unique<platform::RgbdOdometry>();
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
  Diagnostics plot_diag;
  plot_run_top_down(out + "/topdown.png", "objslam run: " + dataset, dataset, out, res.trajectory, nullptr, plot_diag);
  plot_diag.print(stderr);
  if (!opt.quiet)
    std::printf("objslam run: %zu frames, %zu keyframes, %zu landmarks -> %s/{map.csv,trajectory.txt,map.ply,timing.csv,summary.json,topdown.png}\n",
                res.frames, res.keyframes, res.landmarks, out.c_str());
  return 0;
}

CommandRegistrar reg("run", "replay a dataset folder through the pipeline", &cmd_run);

}  // namespace
}  // namespace objslam::apps
