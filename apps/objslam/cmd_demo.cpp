// objslam demo --out OUT: the main job on the embedded default sequence.
// Generates the synthetic office scene (seed 1), replays it through the full
// pipeline (SORT + LSAP association, LLM priors, online solver, odometry
// from the scene's drifting odometry.txt) and, for reference, the same
// without priors; evaluates both against the ground truth; writes map,
// trajectory, report and plots.
#include <sys/stat.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/eval/plot.hpp"
#include "objslam/io/atomic_file.hpp"

namespace objslam::apps {
namespace {

using namespace objslam::sim;
using namespace objslam::eval;

int cmd_demo(int argc, char** argv) {
  std::string out = "out/demo", scene = "office";
  std::uint64_t seed = 1;
  int frames = 0;
  cli::Parser args("objslam demo");
  args.text("--out", &out)
      .text("--scene", &scene)
      .value("--seed",
             [&seed](const std::string& v, std::string* why) {
               return cli::parse_u64(v, &seed) || (*why = "needs a non-negative integer", false);
             })
      .value("--frames", cli::integer(&frames, 0, 10000000, "needs a non-negative integer"));
  std::vector<std::pair<std::string, double>> params;
  add_param_option(args, &params);  // both runs, as objslam run's --param
  const cli::Parser::Result parsed = args.parse(argc, argv);
  if (parsed != cli::Parser::Result::kOk) {
    if (parsed == cli::Parser::Result::kError) args.print_error(stderr);
    std::printf("usage: objslam demo [--out DIR] [--scene NAME] [--seed N] [--frames N] [--param KEY=VALUE ...]\n");
    return parsed == cli::Parser::Result::kHelp ? 0 : 2;
  }
  Diagnostics diag;
  const std::string ds = out + "/dataset";
  std::printf("objslam demo: generating scene '%s' (seed %llu) into %s ...\n", scene.c_str(),
              static_cast<unsigned long long>(seed), ds.c_str());
  std::fflush(stdout);
  if (!generate_scene(scene, seed, frames, ds, true, diag)) {
    diag.print(stderr);
    return 1;
  }
  Experiment ours, none;
  ours.name = "ours (full priors)";
  ours.run.odometry = OdometryInput::kFile;
  ours.run.progress = false;
  ours.run.params = params;
  none.name = "without priors";
  none.run = ours.run;
  none.run.priors = PriorMode::kNone;
  std::printf("objslam demo: running the pipeline ...\n");
  std::fflush(stdout);
  if (!run_experiment(ds, out + "/run", &ours, diag) || !run_experiment(ds, out + "/run-nopriors", &none, diag)) {
    diag.print(stderr);
    std::fprintf(stderr, "objslam demo: %s\n", ours.result.error.c_str());
    return 1;
  }
  plot_top_down(out + "/topdown.png", ds, ours, diag);
  plot_top_down(out + "/topdown-nopriors.png", ds, none, diag);
  plot_latency(out + "/latency.png", {&ours, &none}, diag);
  {
    LinePlot p = iou_error_plot(ours.eval);
    p.title = "3D IoU error over time (ours)";
    write_line_plot_png(out + "/iou_error.png", p, diag);
  }

  std::string md = "# objslam demo report\n\n";
  md += "Scene `" + scene + "`, seed " + std::to_string(seed) + ", " + std::to_string(ours.result.frames) +
        " frames; odometry: the scene's drifting `odometry.txt`; association: SORT + LSAP; online solver.\n\n";
  md += "| run | TP | FP | FN | 3D IoU | centroid err (m) | size err (m) | ATE RMSE (m) | landmarks | keyframes |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Experiment* e : {&ours, &none}) {
    const EvalResult& r = e->eval;
    md += "| " + e->name + " | " + std::to_string(r.tp) + " | " + std::to_string(r.fp) + " | " + std::to_string(r.fn) +
          " | " + fmt(r.iou3d_mean) + " | " + fmt(r.centroid_err_mean_m) + " | " + fmt(r.size_err_mean_m) + " | " +
          (r.ate.valid ? fmt(r.ate.rmse) : std::string("n/a")) + " | " + std::to_string(e->result.landmarks) + " | " +
          std::to_string(e->result.keyframes) + " |\n";
  }
  for (const Experiment* e : {&ours, &none}) {
    const IouTrend& t = e->eval.iou_trend;
    if (!t.valid) continue;
    md += std::string(e == &ours ? "\n" : "") + "IoU error over time, " + e->name + ": mean 1 - IoU of the " +
          std::to_string(t.objects) + " most observed objects " + fmt(t.first_second) +
          " in the first second after each was first seen, " + fmt(t.last) + " at its last snapshot (" +
          fmt(t.ratio(), 2) + "x).\n";
  }
  const LatencyStats ls = latency_stats(ours.result);
  md += "\nPer-frame time of association + optimisation (ours): mean " + fmt(ls.mean_ms) + " ms, p50 " +
        fmt(ls.p50_ms) + " ms, p99 " + fmt(ls.p99_ms) + " ms, max " + fmt(ls.max_ms) + " ms; p99 of the first 10% " +
        fmt(ls.first10_p99_ms) + " ms vs last 10% " + fmt(ls.last10_p99_ms) + " ms; " + fmt(ls.fps, 1) +
        " frames/s for all stages (wall-clock on this machine; see timing.csv).\n\n";
  md += "Files: `run/map.csv`, `run/trajectory.txt`, `run/map.ply`, `run/eval.json`, `run/timing.csv`; plots "
        "`topdown.png`, `topdown-nopriors.png`, `iou_error.png`, `latency.png`.\n";
  write_file_atomic(out + "/report.md", md, diag);
  diag.print(stderr);
  std::printf("%s", md.c_str());
  std::printf("\nobjslam demo: outputs in %s/ (report.md, run/map.csv, run/trajectory.txt, run/map.ply, *.png)\n",
              out.c_str());
  return 0;
}

CommandRegistrar reg("demo", "the main job: synthetic office scene -> pipeline -> evaluation, report, plots",
                     &cmd_demo);

}  // namespace
}  // namespace objslam::apps
