#pragma once
// Building blocks shared by `objslam demo` and `objslam bench paper`:
// generate a scene, run the pipeline on it, evaluate it, plot it.
#include <string>
#include <vector>

#include "objslam/sim/eval.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::sim {

/// Generates scene `scene` with `seed` into `dir` (skipped when dir already
/// holds the same scene.txt). frames <= 0: the scene's default. False with diag.
bool generate_scene(const std::string& scene, std::uint64_t seed, int frames, const std::string& dir,
                    bool images, Diagnostics& diag);

struct Experiment {
  std::string name;       ///< e.g. "ours", "no priors"
  RunOptions run;
  RunResult result;
  EvalResult eval;
  bool ok = false;
  std::string run_dir;
};

/// Runs and evaluates one configuration on a dataset (images via OpenCV).
bool run_experiment(const std::string& dataset, const std::string& run_dir, Experiment* e, Diagnostics& diag);

/// Per-frame latency statistics of a run (association + optimisation by
/// default; `all_stages` adds odometry and detection replay).
struct LatencyStats {
  double mean_ms = 0, p50_ms = 0, p99_ms = 0, max_ms = 0;
  double first10_p99_ms = 0, last10_p99_ms = 0;
  double fps = 0;  ///< 1000 / mean of all stages
};
LatencyStats latency_stats(const RunResult& r, bool all_stages = false);
double percentile(std::vector<double> v, double p);

/// Plots of a run: top-down map (ground truth boxes, estimated ellipses, the
/// estimated and ground-truth trajectories), per-frame latency over the sequence.
bool plot_top_down(const std::string& png, const std::string& dataset, const Experiment& e, Diagnostics& diag);
bool plot_latency(const std::string& png, const std::vector<const Experiment*>& runs, Diagnostics& diag);

/// Markdown table row helpers.
std::string fmt(double v, int decimals = 3);

}  // namespace objslam::sim
