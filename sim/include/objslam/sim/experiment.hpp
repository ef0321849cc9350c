#pragma once
// Building blocks shared by `objslam demo` and `objslam bench paper`:
// generate a scene, run the pipeline on it, evaluate it, plot it.
#include <string>
#include <vector>

#include "objslam/eval/eval.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::sim {

/// Generates scene `scene` with `seed` into `dir` (skipped when dir already
/// holds the same scene.txt). frames <= 0: the scene's default. settings:
/// KEY=VALUE overrides as `objslam synth --set`. False with diag.
bool generate_scene(const std::string& scene, std::uint64_t seed, int frames, const std::string& dir,
                    bool images, Diagnostics& diag,
                    const std::vector<std::pair<std::string, std::string>>& settings = {});

struct Experiment {
  std::string name;       ///< e.g. "ours", "no priors"
  RunOptions run;
  RunResult result;
  eval::EvalResult eval;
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
/// Look of plot_run_top_down: image size, ellipse labels "label#id" or the
/// class name only, label font scale.
struct TopDownStyle {
  int width = 1000, height = 800;
  bool label_ids = true;
  double label_scale = 0.4;
  /// > 0: the view is the trajectories' extent plus this margin (m); map
  /// objects centred outside it are left out and counted in the title.
  double view_around_trajectory_m = 0;
};
/// The same for any run folder: its map.csv and `trajectory`, ground-truth
/// boxes and trajectory when the dataset has them (drawn only), everything
/// estimated moved by `alignment` when given.
bool plot_run_top_down(const std::string& png, const std::string& title, const std::string& dataset,
                       const std::string& run_dir, const std::vector<TrajectoryRow>& trajectory,
                       const Pose* alignment, Diagnostics& diag, const TopDownStyle& style = TopDownStyle{});
bool plot_latency(const std::string& png, const std::vector<const Experiment*>& runs, Diagnostics& diag);

/// Markdown table row helpers.
std::string fmt(double v, int decimals = 3);

// ---------------------------------------------------------------------------
// `objslam bench paper` (sim/bench/paper.cpp): the paper's experiments on the
// synthetic analogues of its data (and on ../shared real data when present).
// ---------------------------------------------------------------------------
struct PaperBenchOptions {
  std::string out = "out/bench";  ///< DIR: report.md, *.csv, *.png, data/, runs/, real/
  bool quick = false;             ///< smoke configuration (see seeds, frames_scale)
  int seeds = 0;                  ///< Table III seeds; 0: 20 (quick: 3)
  double frames_scale = 0;        ///< scales every scene's frames; 0: 1 (quick: 0.2)
  /// Real-data root holding data/tum_fr3_cabinet and data/tum_fr2_desk;
  /// "" or absent: the real-data runs are skipped (with a line in the report).
  std::string shared_dir;
  /// Visual odometry for the fr3_cabinet `--odometry vo` run (the caller
  /// owns it: platform::RgbdOdometry); nullptr: that run is skipped.
  hal::OdometrySource* vo = nullptr;
  // The scenes (defaults: the paper's; tests use "tiny").
  std::vector<std::string> tum_scenes = {"fr1-like", "fr2-like", "fr3-like"};
  std::vector<std::string> ablation_scenes = {"fr2-like", "fr3-like"};
  std::string sparse_scene = "3rscan-like";
  std::string long_scene = "fr3-like";
  int long_frames = 0;            ///< long latency run; 0: 2400 (quick: 600); frames_scale not applied
  /// fr2_desk odometry study: drift seeds 1..real_seeds (0: 5, quick: 1);
  /// real_max_frames > 0 cuts its runs (tests); only_real: skip Tables I-IV,
  /// the long run and the priors evaluation (tests of the real-data part).
  int real_seeds = 0;
  int real_max_frames = 0;
  bool only_real = false;
  /// --param KEY=VALUE for every run (before each run's own settings): an
  /// ablation of one core parameter over the whole bench.
  std::vector<std::pair<std::string, double>> params;
  std::FILE* log = nullptr;       ///< progress lines; nullptr: silent
};

struct PaperBenchResult {
  bool ok = false;                 ///< every run succeeded
  std::size_t runs = 0, failed = 0;
  double wall_s = 0;
  std::string report;              ///< report.md text
  std::vector<std::string> files;  ///< written files (relative to out)
};

/// Runs every experiment, writes the report, CSVs and plots into opt.out.
/// Problems go to diag; false when the output folder cannot be written or a
/// run failed (the report then names the failed runs).
bool run_paper_bench(const PaperBenchOptions& opt, Diagnostics& diag, PaperBenchResult* result);

}  // namespace objslam::sim
