// `objslam bench paper`: the paper's experiments (Tables I-IV, runtime,
// priors evaluation) on synthetic analogues of its data, plus the real
// sequences in ../shared when present. Every number in the report and the
// CSVs is computed here from a run (RunResult, evaluate()), never typed in;
// the paper's figures are quoted beside them as text.
//
// Layout of OUT:
//   report.md, table1.csv ... table4.csv, table3_runs.csv, runtime.csv,
//   latency.csv, latency_long.csv, priors_eval.csv, priors_eval_categories.csv,
//   real.csv, real_fr2.csv, real_fr2_classes.csv, *.png
//   data/<scene>-s<seed>-f<frames>[-noimg]/   generated datasets (cached: a
//                                             second bench reuses them)
//   runs/<group>/<scene>-s<seed>/<config>/    run outputs + eval.json
//   real/<sequence>/                          imported real datasets, real/runs/
//   real/fr2_desk-odom-gt/, real/fr2_desk-drift-s<k>/  fr2_desk with an odometry.txt
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "objslam/core/capacity.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/io_names.hpp"
#include "objslam/sim/llm_eval.hpp"
#include "objslam/sim/objects.hpp"
#include "objslam/eval/plot.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/sim/synth.hpp"

namespace objslam::sim {

using namespace objslam::eval;  // the metrics and plots (eval/)
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// CSV number: %.6f, empty when undefined (not finite).
std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}
std::string num(std::size_t v) { return std::to_string(v); }

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string text() const {
    std::string s;
    auto line = [&s](const std::vector<std::string>& cells) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (i) s += ',';
        const bool quote = cells[i].find_first_of(",\"") != std::string::npos;
        if (!quote) {
          s += cells[i];
          continue;
        }
        s += '"';
        for (char c : cells[i]) s += c == '"' ? std::string("\"\"") : std::string(1, c);
        s += '"';
      }
      s += '\n';
    };
    line(header);
    for (const auto& r : rows) line(r);
    return s;
  }
};

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
/// Sample standard deviation (n - 1); 0 for one value, NaN for none.
double std_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  if (v.size() == 1) return 0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

const char* prior_letter(PriorMode m) {
  switch (m) {
    case PriorMode::kNone: return "N";
    case PriorMode::kOrientation: return "O";
    case PriorMode::kSize: return "S";
    case PriorMode::kFull: return "F";
  }
  return "?";
}
constexpr std::array<PriorMode, 4> kAllPriors = {PriorMode::kNone, PriorMode::kOrientation, PriorMode::kSize,
                                                 PriorMode::kFull};

/// Per-stage statistics of a run's timing rows (plus "total").
struct StageStat {
  std::string stage;
  double mean = 0, p50 = 0, p99 = 0, max = 0;
};
std::vector<StageStat> stage_stats(const RunResult& r) {
  std::vector<StageStat> out;
  const std::size_t n = r.stages.size();
  for (std::size_t k = 0; k <= n; ++k) {
    std::vector<double> v;
    for (const auto& row : r.timing) {
      double x = 0;
      if (k < n) {
        x = k < row.ms.size() ? row.ms[k] : 0;
      } else {
        for (double m : row.ms) x += m;
      }
      v.push_back(x);
    }
    StageStat s;
    s.stage = k < n ? r.stages[k] : "total";
    s.mean = mean_of(v);
    s.p50 = percentile(v, 50);
    s.p99 = percentile(v, 99);
    s.max = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    out.push_back(s);
  }
  return out;
}

/// Per-frame core time (association + optimisation), as latency_stats().
std::vector<double> core_ms(const RunResult& r) {
  std::vector<double> v;
  for (const auto& row : r.timing) {
    double x = 0;
    for (std::size_t k = 0; k < row.ms.size() && k < r.stages.size(); ++k)
      if (r.stages[k] == "association" || r.stages[k] == "optimisation") x += row.ms[k];
    v.push_back(x);
  }
  return v;
}

/// The sequence cut into 10 consecutive parts: (first frame, frames, mean, p99) of each.
struct Decile {
  std::size_t first = 0, n = 0;
  double mean = 0, p99 = 0;
};
std::vector<Decile> deciles(const std::vector<double>& v) {
  std::vector<Decile> out;
  if (v.size() < 10) return out;
  for (std::size_t d = 0; d < 10; ++d) {
    const std::size_t a = v.size() * d / 10, b = v.size() * (d + 1) / 10;
    const std::vector<double> part(v.begin() + static_cast<long>(a), v.begin() + static_cast<long>(b));
    out.push_back({a, b - a, mean_of(part), percentile(part, 99)});
  }
  return out;
}

std::vector<TimedPose> to_timed(const std::vector<TrajectoryRow>& rows) {
  std::vector<TimedPose> v;
  v.reserve(rows.size());
  for (const auto& r : rows) {
    TimedPose p;
    p.t_ns = r.t_ns;
    p.pose = r.T_w_c;
    v.push_back(p);
  }
  return v;
}

double mean_observations(const RunResult& r) {
  if (r.map.empty()) return kNaN;
  double s = 0;
  for (const auto& m : r.map) s += m.observations;
  return s / static_cast<double>(r.map.size());
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      if (p != std::string::npos) cpu = line.substr(p + 2);
      break;
    }
  }
  struct utsname u {};
  std::string os = "unknown OS";
  if (::uname(&u) == 0) os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return cpu + ", " + std::to_string(n) + " logical CPU(s) online, " + os;
}

std::string ms_or_na(bool ok, double v, int dec = 3) { return ok ? fmt(v, dec) : std::string("n/a"); }

// ---------------------------------------------------------------------------
// The bench
// ---------------------------------------------------------------------------

/// One scene of Tables I/II/IV: a dataset and up to four prior modes.
struct SceneRuns {
  std::string scene, dataset;
  int frames = 0;
  std::size_t gt_objects = 0;
  double odom_ate = kNaN;
  std::size_t odom_pairs = 0;
  std::array<Experiment, 4> runs;  ///< indexed by PriorMode
  std::array<bool, 4> have{};
  std::array<bool, 4> ok{};
  bool in_table1 = false, in_ablation = false;
};

/// One run of the synthetic drift study (drift.csv): a Table I scene with the
/// fr2_desk drift model as its odometry.txt.
struct DriftRun {
  std::string scene, dataset;
  std::uint64_t seed = 0;
  PriorMode priors = PriorMode::kFull;
  Experiment e;
  bool ok = false;
  double odom_ate = kNaN;
};

struct SparseRun {
  std::uint64_t seed = 0;
  std::string dataset;
  SolveMode solve = SolveMode::kOnline;
  PriorMode priors = PriorMode::kNone;
  Experiment e;
  bool ok = false;
};

/// The sparse runs of one solver and prior mode, pooled (table3.csv and the
/// report's Table III): counts and TP totals over all of them, and each run's
/// mean 3D IoU, centroid and size error where it has a TP.
struct SparseAggregate {
  std::vector<double> iou, cen, siz;
  std::size_t n = 0, tp = 0, fp = 0, fn = 0;
};
SparseAggregate aggregate_sparse(const std::vector<SparseRun>& runs, SolveMode solve, PriorMode m) {
  SparseAggregate a;
  for (const auto& sr : runs) {
    if (!sr.ok || sr.solve != solve || sr.priors != m) continue;
    ++a.n;
    a.tp += sr.e.eval.tp;
    a.fp += sr.e.eval.fp;
    a.fn += sr.e.eval.fn;
    if (sr.e.eval.tp == 0) continue;
    a.iou.push_back(sr.e.eval.iou3d_mean);
    a.cen.push_back(sr.e.eval.centroid_err_mean_m);
    a.siz.push_back(sr.e.eval.size_err_mean_m);
  }
  return a;
}

/// One run of the short-arc sparse study (table3_short.csv): 12 frames on a
/// 0.4-0.9 rad arc, so most objects are seen in 2-6 frames (issue 13).
struct ShortArcRun {
  std::uint64_t seed = 0;
  double sweep_rad = 0;
  PriorMode priors = PriorMode::kNone;
  Experiment e;
  bool ok = false;
  /// Ground-truth objects by the number of frames the detector saw them in:
  /// 0, exactly 1, >= 2; and how many of the >= 2 ones are in the map (TP).
  std::size_t gt = 0, seen0 = 0, seen1 = 0, seen2 = 0, tp_seen2 = 0;
};

struct RealRun {
  std::string sequence, odometry, note;
  bool ran = false, ok = false;
  Experiment e;
  double ate = kNaN;
  std::size_t ate_pairs = 0;
};

/// One fr2_desk run of the real-data odometry study (real_fr2.csv).
struct Fr2Run {
  PriorMode priors = PriorMode::kFull;
  std::string odometry;  ///< "gt" (--odometry gt), "file-gt" (groundtruth.txt as odometry.txt), "drift"
  std::uint64_t seed = 0;  ///< drift seed (0: none)
  std::string dataset;
  bool ran = false, ok = false;
  Experiment e;
  double odom_ate = kNaN, ate = kNaN;  ///< of the odometry given, of the output trajectory (m)
  /// The output's RMSE without the alignment (m): the run's frame is the ground truth's (the odometry
  /// starts at its first pose), so with exact odometry this is how far the objects moved the poses.
  double ate_unaligned = kNaN;
  std::size_t odom_pairs = 0, ate_pairs = 0;
  long long merges = -1;               ///< summary.json counters.landmarks_merged (-1: not found)
  double within_4m = kNaN;             ///< share of landmarks within 4 m of the nearest camera position
  std::map<std::string, int> per_class;
  std::string key() const {
    return odometry + (seed ? "-s" + std::to_string(seed) : std::string()) + "-" + prior_mode_name(priors);
  }
};

/// Odometry ATE below this (0.1 mm) is "exact": no output/odometry ratio.
constexpr double kExactOdometryAte = 1e-4;
/// The paper's Table II count of ground-truth objects in fr2 (its other figures: kPaper below).
constexpr int kPaperFr2Objects = 29;

/// The paper's figures that report.md quotes beside ours, as printed in Jiao,
/// Qiu, Christensen, "Real-Time Indoor Object SLAM with LLM-Enhanced Priors"
/// (strings, so that they are quoted digit for digit).
struct PaperFigures {
  // Table I: the full system ("ours") on TUM RGB-D fr1 / fr2 / fr3, next to
  // our scenes of the same name; 3D IoU and centroid error (m).
  const char* tum_scene[3];
  const char* tum_iou[3];
  const char* tum_centroid_m[3];
  // Table III: 3RScan, online; [0] without priors, [1] ours.
  const char* rscan_iou[2];
  const char* rscan_centroid_m[2];
  const char* rscan_size_m[2];
  // The evaluation of the LLM size and orientation priors; [0] 3RScan, [1] TUM:
  // mean relative size error, orientation accuracy strict and weighted.
  const char* priors_mre[2];
  const char* priors_strict[2];
  const char* priors_weighted[2];
  // The paper's text on its runtime: from [0] Hz to [1] Hz as its graph grew, [2] slower.
  const char* rate_hz[3];
};
constexpr PaperFigures kPaper = {
    {"fr1-like", "fr2-like", "fr3-like"},
    {"0.242", "0.378", "0.326"},
    {"0.077", "0.062", "0.048"},
    {"0.320", "0.430"},
    {"0.223", "0.090"},
    {"0.318", "0.095"},
    {"35.2%", "30.8%"},
    {"64.8%", "66.7%"},
    {"68.9%", "77.8%"},
    {"20", "2.5", "8x"},
};
/// Output ATE / odometry ATE; NaN when the odometry is exact or either is missing.
double fr2_ratio(const Fr2Run& r) {
  if (!std::isfinite(r.ate) || !std::isfinite(r.odom_ate) || r.odom_ate < kExactOdometryAte) return kNaN;
  return r.ate / r.odom_ate;
}

class Bench {
 public:
  Bench(const PaperBenchOptions& opt, Diagnostics& diag, PaperBenchResult* res)
      : opt_(opt), diag_(diag), res_(res), out_(opt.out) {}

  bool run();

 private:
  void log(const char* format, ...) __attribute__((format(printf, 2, 3))) {
    if (!opt_.log) return;
    std::va_list ap;
    va_start(ap, format);
    std::fprintf(opt_.log, "[bench %6.1fs] ", seconds_since(t0_));
    std::vfprintf(opt_.log, format, ap);
    std::fprintf(opt_.log, "\n");
    std::fflush(opt_.log);
    va_end(ap);
  }
  bool write(const std::string& rel, const std::string& text) {
    const bool ok = write_file_atomic(out_ + "/" + rel, text, diag_);
    if (ok) res_->files.push_back(rel);
    return ok;
  }
  void fail(const std::string& what) {
    failures_.push_back(what);
    log("FAILED: %s", what.c_str());
  }
  /// The last problem reported ("file:line: error: ..."), to name why a step failed.
  std::string last_problem() const { return diag_.items().empty() ? std::string() : diag_.items().back().str(); }
  int scaled(int frames, int minimum) const {
    return std::max(minimum, static_cast<int>(std::lround(static_cast<double>(frames) * scale_)));
  }
  int default_frames(const std::string& scene) const {
    synth::SceneSpec spec;
    return synth::named_scene(scene, &spec) ? spec.frames : 300;
  }
  /// Generates (or reuses) a dataset; "" on failure.
  std::string dataset(const std::string& scene, std::uint64_t seed, int frames, bool images,
                      const std::vector<std::pair<std::string, std::string>>& settings = {},
                      const std::string& suffix = "") {
    const std::string rel = "data/" + scene + "-s" + std::to_string(seed) + "-f" + std::to_string(frames) +
                            (images ? "" : "-noimg") + suffix;
    const std::string dir = out_ + "/" + rel;
    const auto t = Clock::now();
    if (!generate_scene(scene, seed, frames, dir, images, diag_, settings)) {
      fail("generate " + rel);
      return "";
    }
    gen_s_ += seconds_since(t);
    log("dataset %s ready (%.1f s)", rel.c_str(), seconds_since(t));
    return dir;
  }
  /// Runs one configuration; evaluates it when the dataset has ground truth.
  bool run_one(const std::string& ds, const std::string& rel_run, Experiment* e, hal::OdometrySource* ext,
               bool with_eval) {
    OpenCvImageLoader loader;
    e->run_dir = out_ + "/" + rel_run;
    e->run.checkpoint_frames = 0;
    e->run.params.insert(e->run.params.begin(), opt_.params.begin(), opt_.params.end());
    e->run.progress = false;
    e->run.quiet = true;
    const auto t = Clock::now();
    ++res_->runs;
    e->ok = run_dataset(ds, e->run_dir, e->run, &loader, ext, diag_, &e->result);
    if (!e->ok) {
      fail("run " + rel_run + ": " + e->result.error);
      return false;
    }
    if (with_eval) {
      EvalOptions eo;
      eo.curve_objects = 0;  // every TP: the IoU-error plots average over all of them
      e->eval = evaluate(e->run_dir, ds, eo, diag_);
      write_file_atomic(e->run_dir + "/eval.json", eval_json(e->eval), diag_);
      write_file_atomic(e->run_dir + "/iou_curves.csv", curves_csv(e->eval), diag_);
      if (!e->eval.ok) {
        fail("evaluate " + rel_run);
        e->ok = false;
        return false;
      }
    }
    log("run %s: %zu frames, %zu landmarks (%.1f s)", rel_run.c_str(), e->result.frames, e->result.landmarks,
        seconds_since(t));
    return true;
  }
  std::string rel(const std::string& path) const {
    const std::string p = out_ + "/";
    return path.rfind(p, 0) == 0 ? path.substr(p.size()) : path;
  }
  std::string rel(const Experiment& e) const { return rel(e.run_dir); }

  void tum_tables();
  void synthetic_drift();
  void sparse_table();
  void short_arcs();
  void long_run();
  void priors_eval();
  void real_data();
  void skip_real_data(const std::string& why);
  void fr3_cabinet(const std::string& cab_src);
  void write_real_csv();
  void plots();
  // report.md, one section each; report() puts them together.
  std::string report() const;
  std::string report_intro() const;
  std::string table1_report() const;
  std::string drift_report() const;
  std::string table2_report() const;
  std::string table3_report() const;
  std::string table4_report() const;
  std::string runtime_report() const;
  std::string long_run_deciles_report() const;
  std::string priors_report() const;
  std::string real_data_report() const;
  std::string fr2_report() const;
  std::string short_arc_report() const;

  const PaperBenchOptions& opt_;
  Diagnostics& diag_;
  PaperBenchResult* res_;
  std::string out_;
  Clock::time_point t0_ = Clock::now();
  double scale_ = 1;
  int seeds_ = 20, long_frames_ = 2400, sparse_frames_ = 40;
  std::vector<std::string> failures_;
  std::vector<SceneRuns> scenes_;
  std::vector<SparseRun> sparse_;
  std::vector<DriftRun> drift_;
  std::vector<ShortArcRun> short_;
  std::vector<std::string> sparse_datasets_;
  Experiment long_;
  bool long_ok_ = false;
  std::string long_ds_;
  std::vector<std::pair<std::string, PriorsEval>> priors_;
  std::vector<RealRun> real_;
  std::string real_skipped_;
  void fr2_desk(const std::string& src);
  bool fr2_import(const std::string& src, const std::string& ds);
  void fr2_odometry_datasets(const std::string& src, const std::string& ds, std::string* ds_file,
                             std::map<std::uint64_t, std::string>* ds_drift);
  void fr2_configure(Fr2Run& r) const;
  void fr2_measure(Fr2Run& r, const std::vector<TimedPose>& gt);
  void fr2_overview_row();
  void write_fr2_csv();
  std::vector<Fr2Run> fr2_;
  std::vector<std::uint64_t> fr2_seeds_;
  std::map<std::string, double> section_s_;
  double gen_s_ = 0;  ///< time spent generating (or checking cached) datasets
};

// --- Tables I, II, IV -------------------------------------------------------
void Bench::tum_tables() {
  const auto t = Clock::now();
  std::vector<std::string> names = opt_.tum_scenes;
  for (const auto& s : opt_.ablation_scenes)
    if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  for (const auto& name : names) {
    SceneRuns sr;
    sr.scene = name;
    sr.in_table1 = std::find(opt_.tum_scenes.begin(), opt_.tum_scenes.end(), name) != opt_.tum_scenes.end();
    sr.in_ablation =
        std::find(opt_.ablation_scenes.begin(), opt_.ablation_scenes.end(), name) != opt_.ablation_scenes.end();
    sr.frames = scaled(default_frames(name), 20);
    sr.dataset = dataset(name, 1, sr.frames, true);
    if (sr.dataset.empty()) {
      scenes_.push_back(std::move(sr));
      continue;
    }
    // The odometry input's own ATE (same alignment as the runs' ATE).
    {
      std::vector<TimedPose> odo, gt;
      Diagnostics quiet;
      if (read_tum_trajectory(sr.dataset + "/odometry.txt", odo, quiet) &&
          read_tum_trajectory(sr.dataset + "/groundtruth.txt", gt, quiet)) {
        const AteStats a = ate(odo, gt);
        if (a.valid) {
          sr.odom_ate = a.rmse;
          sr.odom_pairs = a.pairs;
        }
      }
    }
    for (PriorMode m : kAllPriors) {
      const bool needed = m == PriorMode::kNone || m == PriorMode::kFull || sr.in_ablation;
      if (!needed) continue;
      const std::size_t k = static_cast<std::size_t>(m);
      Experiment& e = sr.runs[k];
      e.name = name + ": " + (m == PriorMode::kFull ? std::string("ours (priors full)") : std::string("priors ") + prior_mode_name(m));
      e.run.odometry = OdometryInput::kFile;
      e.run.association = AssociationMode::kFull;
      e.run.solve = SolveMode::kOnline;
      e.run.priors = m;
      sr.have[k] = true;
      sr.ok[k] = run_one(sr.dataset, "runs/tum/" + name + "-s1/" + prior_mode_name(m), &e, nullptr, true);
      if (sr.ok[k]) sr.gt_objects = e.eval.tp + e.eval.fn;
    }
    scenes_.push_back(std::move(sr));
  }

  CsvTable t1{{"scene", "seed", "frames", "gt_objects", "priors", "tp", "fp", "fn", "precision", "recall", "iou3d",
               "centroid_err_m", "size_err_m", "ate_rmse_m", "odometry_ate_rmse_m", "landmarks", "keyframes",
               "run_dir", "dataset"},
              {}};
  CsvTable t2{{"scene", "priors", "gt_objects", "tp", "fp", "fn", "precision", "recall", "run_dir"}, {}};
  CsvTable t4{{"scene", "ablation", "priors", "tp", "fp", "fn", "iou3d", "centroid_err_m", "size_err_m",
               "ate_rmse_m", "run_dir"},
              {}};
  for (const auto& sr : scenes_) {
    for (PriorMode m : kAllPriors) {
      const std::size_t k = static_cast<std::size_t>(m);
      if (!sr.ok[k]) continue;
      const Experiment& e = sr.runs[k];
      const EvalResult& r = e.eval;
      const bool table1_mode = m == PriorMode::kNone || m == PriorMode::kFull;
      if (sr.in_table1 && table1_mode) {
        t1.rows.push_back({sr.scene, "1", std::to_string(sr.frames), num(sr.gt_objects), prior_mode_name(m), num(r.tp),
                           num(r.fp), num(r.fn), num(r.precision), num(r.recall),
                           r.tp ? num(r.iou3d_mean) : "", r.tp ? num(r.centroid_err_mean_m) : "",
                           r.tp ? num(r.size_err_mean_m) : "", r.ate.valid ? num(r.ate.rmse) : "",
                           num(sr.odom_ate), num(e.result.landmarks), num(e.result.keyframes), rel(e),
                           rel(sr.dataset)});
        t2.rows.push_back({sr.scene, prior_mode_name(m), num(sr.gt_objects), num(r.tp), num(r.fp), num(r.fn),
                           num(r.precision), num(r.recall), rel(e)});
      }
      if (sr.in_ablation)
        t4.rows.push_back({sr.scene, prior_letter(m), prior_mode_name(m), num(r.tp), num(r.fp), num(r.fn),
                           r.tp ? num(r.iou3d_mean) : "", r.tp ? num(r.centroid_err_mean_m) : "",
                           r.tp ? num(r.size_err_mean_m) : "", r.ate.valid ? num(r.ate.rmse) : "", rel(e)});
    }
  }
  write("table1.csv", t1.text());
  write("table2.csv", t2.text());
  write("table4.csv", t4.text());
  section_s_["tum"] = seconds_since(t);
}

// --- Table III --------------------------------------------------------------
void Bench::sparse_table() {
  const auto t = Clock::now();
  for (int s = 1; s <= seeds_; ++s) {
    const std::uint64_t seed = static_cast<std::uint64_t>(s);
    const std::string ds = dataset(opt_.sparse_scene, seed, sparse_frames_, true);
    if (ds.empty()) continue;
    sparse_datasets_.push_back(ds);
    for (SolveMode solve : {SolveMode::kOnline, SolveMode::kBatch}) {
      for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
        SparseRun sr;
        sr.seed = seed;
        sr.dataset = ds;
        sr.solve = solve;
        sr.priors = m;
        sr.e.name = std::string(solve == SolveMode::kOnline ? "online" : "batch") + " priors " + prior_mode_name(m);
        sr.e.run.odometry = OdometryInput::kGroundTruth;
        sr.e.run.association = AssociationMode::kOracle;
        sr.e.run.solve = solve;
        sr.e.run.priors = m;
        sr.ok = run_one(ds,
                        "runs/sparse/" + opt_.sparse_scene + "-s" + std::to_string(s) + "/" +
                            (solve == SolveMode::kOnline ? "online" : "batch") + "-" + prior_mode_name(m),
                        &sr.e, nullptr, true);
        sparse_.push_back(std::move(sr));
      }
    }
  }
  CsvTable runs{{"scene", "seed", "solver", "priors", "tp", "fp", "fn", "iou3d", "centroid_err_m", "size_err_m",
                 "run_dir", "dataset"},
                {}};
  CsvTable agg{{"solver", "priors", "seeds", "seeds_with_tp", "tp", "fp", "fn", "iou3d_mean", "iou3d_std",
                "centroid_err_mean_m", "centroid_err_std_m", "size_err_mean_m", "size_err_std_m"},
               {}};
  for (const auto& sr : sparse_) {
    if (!sr.ok) continue;
    const EvalResult& r = sr.e.eval;
    runs.rows.push_back({opt_.sparse_scene, std::to_string(sr.seed), sr.solve == SolveMode::kOnline ? "online" : "batch",
                         prior_mode_name(sr.priors), num(r.tp), num(r.fp), num(r.fn), r.tp ? num(r.iou3d_mean) : "",
                         r.tp ? num(r.centroid_err_mean_m) : "", r.tp ? num(r.size_err_mean_m) : "", rel(sr.e),
                         rel(sr.dataset)});
  }
  for (SolveMode solve : {SolveMode::kOnline, SolveMode::kBatch}) {
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      const SparseAggregate a = aggregate_sparse(sparse_, solve, m);
      agg.rows.push_back({solve == SolveMode::kOnline ? "online" : "batch", prior_mode_name(m), num(a.n),
                          num(a.iou.size()), num(a.tp), num(a.fp), num(a.fn), num(mean_of(a.iou)), num(std_of(a.iou)),
                          num(mean_of(a.cen)), num(std_of(a.cen)), num(mean_of(a.siz)), num(std_of(a.siz))});
    }
  }
  write("table3_runs.csv", runs.text());
  write("table3.csv", agg.text());
  section_s_["sparse"] = seconds_since(t);
}

// --- short arcs: objects seen in few views (issue 13) ------------------------
namespace {
/// Frames (distinct timestamps) in which each instance id was detected.
std::map<int, std::size_t> frames_per_instance(const std::string& detections_csv, Diagnostics& diag) {
  std::vector<DetectionRow> rows;
  std::map<int, std::size_t> n;
  if (!read_detections_csv(detections_csv, DetectionReadOptions{}, rows, diag)) return n;
  std::map<int, std::int64_t> last_t;
  for (const DetectionRow& d : rows) {
    if (d.instance < 0) continue;
    auto it = last_t.find(d.instance);
    if (it != last_t.end() && it->second == d.t_ns) continue;  // two boxes of one object in a frame
    last_t[d.instance] = d.t_ns;
    ++n[d.instance];
  }
  return n;
}
}  // namespace

void Bench::short_arcs() {
  const auto t = Clock::now();
  constexpr int kFrames = 12;
  for (int s = 1; s <= seeds_; ++s) {
    const std::uint64_t seed = static_cast<std::uint64_t>(s);
    // Arcs of 0.4 .. 0.9 rad, cycling with the seed (the regime).
    const double sweep = 0.4 + 0.1 * static_cast<double>((s - 1) % 6);
    char sw[32];
    std::snprintf(sw, sizeof sw, "%.1f", sweep);
    const std::string ds =
        dataset(opt_.sparse_scene, seed, kFrames, true, {{"orbit_sweep", sw}}, std::string("-arc") + sw);
    if (ds.empty()) continue;
    std::map<int, std::size_t> seen = frames_per_instance(ds + "/detections.csv", diag_);
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      ShortArcRun r;
      r.seed = seed;
      r.sweep_rad = sweep;
      r.priors = m;
      r.e.name = std::string("short arc priors ") + prior_mode_name(m);
      r.e.run.odometry = OdometryInput::kGroundTruth;
      r.e.run.association = AssociationMode::kOracle;
      r.e.run.solve = SolveMode::kOnline;
      r.e.run.priors = m;
      r.ok = run_one(ds, "runs/short/" + opt_.sparse_scene + "-s" + std::to_string(s) + "/" + prior_mode_name(m), &r.e,
                     nullptr, true);
      if (r.ok) {
        std::vector<int> gt_ids;
        for (const auto& mt : r.e.eval.matches) gt_ids.push_back(mt.gt_instance);
        for (int id : r.e.eval.fn_instances) gt_ids.push_back(id);
        r.gt = gt_ids.size();
        for (int id : gt_ids) {
          const auto it = seen.find(id);
          const std::size_t k = it == seen.end() ? 0 : it->second;
          (k == 0 ? r.seen0 : k == 1 ? r.seen1 : r.seen2) += 1;
        }
        for (const auto& mt : r.e.eval.matches) {
          const auto it = seen.find(mt.gt_instance);
          if (it != seen.end() && it->second >= 2) ++r.tp_seen2;
        }
      }
      short_.push_back(std::move(r));
    }
  }
  CsvTable runs{{"scene", "seed", "sweep_rad", "priors", "gt_objects", "seen_0_frames", "seen_1_frame",
                 "seen_2plus_frames", "tp", "tp_seen_2plus", "fp", "iou3d", "centroid_err_m", "size_err_m", "run_dir"},
                {}};
  for (const auto& r : short_) {
    if (!r.ok) continue;
    const EvalResult& ev = r.e.eval;
    runs.rows.push_back({opt_.sparse_scene, std::to_string(r.seed), num(r.sweep_rad), prior_mode_name(r.priors), num(r.gt),
                         num(r.seen0), num(r.seen1), num(r.seen2), num(ev.tp), num(r.tp_seen2), num(ev.fp),
                         ev.tp ? num(ev.iou3d_mean) : "", ev.tp ? num(ev.centroid_err_mean_m) : "",
                         ev.tp ? num(ev.size_err_mean_m) : "", rel(r.e)});
  }
  write("table3_short.csv", runs.text());
  section_s_["short"] = seconds_since(t);
}

// --- Long run: latency over the sequence ------------------------------------
void Bench::long_run() {
  const auto t = Clock::now();
  long_ds_ = dataset(opt_.long_scene, 1, long_frames_, false);
  if (long_ds_.empty()) return;
  long_.name = "long run (" + opt_.long_scene + ", " + std::to_string(long_frames_) + " frames, monocular)";
  long_.run.odometry = OdometryInput::kFile;
  long_.run.depth = false;
  long_ok_ = run_one(long_ds_, "runs/long/" + opt_.long_scene + "-s1/full", &long_, nullptr, true);
  if (long_ok_) {
    CsvTable lat{{"frame", "timestamp", "core_ms", "total_ms"}, {}};
    for (std::size_t i = 0; i < long_.result.timing.size(); ++i) {
      const auto& row = long_.result.timing[i];
      double core = 0, tot = 0;
      for (std::size_t k = 0; k < row.ms.size(); ++k) {
        tot += row.ms[k];
        if (k < long_.result.stages.size() &&
            (long_.result.stages[k] == "association" || long_.result.stages[k] == "optimisation"))
          core += row.ms[k];
      }
      char ts[32];
      std::snprintf(ts, sizeof ts, "%.6f", static_cast<double>(row.t_ns) * 1e-9);
      lat.rows.push_back({std::to_string(i), ts, num(core), num(tot)});
    }
    write("latency_long.csv", lat.text());
    CsvTable dec{{"part", "first_frame", "frames", "core_mean_ms", "core_p99_ms"}, {}};
    const auto parts = deciles(core_ms(long_.result));
    for (std::size_t d = 0; d < parts.size(); ++d)
      dec.rows.push_back({std::to_string(d + 1), num(parts[d].first), num(parts[d].n), num(parts[d].mean),
                          num(parts[d].p99)});
    write("latency_deciles.csv", dec.text());
  }
  section_s_["long"] = seconds_since(t);
}

// --- Priors evaluation (issue 9) ---------------------------------------------
void Bench::priors_eval() {
  const PriorsTable& table = PriorsTable::builtin_coco80();
  auto eval_group = [&](const std::string& group, const std::vector<std::string>& datasets) {
    std::vector<ObjectRow> rows;
    for (const auto& ds : datasets) {
      std::vector<ObjectRow> r;
      if (read_objects_csv(ds + "/objects.csv", r, diag_)) rows.insert(rows.end(), r.begin(), r.end());
    }
    if (rows.empty()) return;
    PriorsEval pe;
    if (evaluate_priors(table, rows, group + " objects.csv", pe, diag_)) priors_.emplace_back(group, pe);
  };
  std::vector<std::string> tum;
  for (const auto& sr : scenes_)
    if (!sr.dataset.empty()) tum.push_back(sr.dataset);
  eval_group(opt_.sparse_scene, sparse_datasets_);
  eval_group("TUM-like", tum);
  CsvTable t{{"group", "objects", "unmatched", "mre", "volume_exceed_share", "orientation_strict",
              "orientation_weighted"},
             {}};
  CsvTable c{{"group", "label", "n", "mre"}, {}};
  for (const auto& [g, pe] : priors_) {
    t.rows.push_back({g, num(pe.objects), num(pe.unmatched), num(pe.mre), num(pe.volume_exceed_share),
                      num(pe.orientation_strict), num(pe.orientation_weighted)});
    for (const auto& [label, ce] : pe.per_category) c.rows.push_back({g, label, num(ce.n), num(ce.mre)});
  }
  write("priors_eval.csv", t.text());
  write("priors_eval_categories.csv", c.text());
}

// --- Real data ----------------------------------------------------------------
namespace {
/// dst becomes a symbolic link to src, unless dst exists or src does not (a
/// warning when the link cannot be made); with_dirs: a folder gets a
/// directory link.
void link_path(const std::string& src, const std::string& dst, bool with_dirs, Diagnostics& diag) {
  std::error_code e2;
  if (fs::exists(fs::symlink_status(dst, e2)) || !fs::exists(src, e2)) return;
  const fs::path target = fs::absolute(src, e2);
  if (with_dirs && fs::is_directory(target, e2)) fs::create_directory_symlink(target, dst, e2);
  else fs::create_symlink(target, dst, e2);
  if (e2) diag.warning(dst, 0, "cannot link to " + target.string() + ": " + e2.message());
}

/// The importers' options for TUM RGB-D's 640x480 images.
ImportOptions tum_import_options() {
  ImportOptions io;
  io.image_width = 640;
  io.image_height = 480;
  return io;
}

/// The ATE of a successful run against the dataset's groundtruth.txt, when there is one.
void add_real_ate(RealRun& rr, const std::string& ds) {
  if (!rr.ok) return;
  std::vector<TimedPose> gt;
  Diagnostics quiet;
  if (read_tum_trajectory(ds + "/groundtruth.txt", gt, quiet)) {
    const AteStats a = ate(to_timed(rr.e.result.trajectory), gt);
    if (a.valid) {
      rr.ate = a.rmse;
      rr.ate_pairs = a.pairs;
    }
  }
}
}  // namespace

void Bench::real_data() {
  const auto t = Clock::now();
  const std::string root = opt_.shared_dir;
  std::error_code ec;
  if (root.empty() || !fs::is_directory(root + "/data", ec)) {
    skip_real_data(root.empty() ? std::string("no shared data folder given") : "`" + root + "/data` is absent");
    return;
  }
  fr3_cabinet(root + "/data/tum_fr3_cabinet");
  // (b) fr2_desk: OA-SLAM's YOLOv5 detections, no images: monocular; the
  // odometry study (Bench::fr2_desk) adds its runs to fr2_ and the
  // ground-truth-odometry, priors-full one to real_.
  fr2_desk(root + "/data/tum_fr2_desk");
  write_real_csv();
  section_s_["real"] = seconds_since(t);
}

/// No real data: the reason for the report and the CSV files with their headers only.
void Bench::skip_real_data(const std::string& why) {
  real_skipped_ = why;
  log("real data skipped: %s", real_skipped_.c_str());
  write("real.csv", "sequence,odometry,frames,keyframes,landmarks,obs_per_landmark,ate_rmse_m,ate_pairs,"
                    "ms_per_frame_mean,ms_per_frame_p99,fps,run_dir\n");
  write("real_fr2.csv", "sequence,priors,odometry,seed,frames,keyframes,landmarks,landmark_capacity,paper_objects,merges,"
                        "within_4m_share,odometry_ate_m,odometry_ate_pairs,ate_rmse_m,ate_pairs,ate_ratio,"
                        "ms_per_frame_mean,dataset,run_dir\n");
  write("real_fr2_classes.csv", "priors,odometry,seed,label,landmarks,run_dir\n");
}

/// (a) fr3_cabinet: EllipsoidSLAM boxes, real RGB-D, imported into
/// real/fr3_cabinet; runs with ground-truth and (when given) visual odometry.
void Bench::fr3_cabinet(const std::string& cab_src) {
  std::error_code ec;
  if (!fs::is_directory(cab_src, ec)) {
    RealRun rr;
    rr.sequence = "fr3_cabinet";
    rr.note = "skipped: " + cab_src + " absent";
    real_.push_back(std::move(rr));
    return;
  }
  const std::string ds = out_ + "/real/fr3_cabinet";
  fs::create_directories(ds, ec);
  ImportOptions io = tum_import_options();
  std::vector<DetectionRow> rows;
  const bool imported = stem_times_from_rgb_list(cab_src + "/rgb.txt", io.stem_times, diag_) &&
                        import_ellipsoid(cab_src + "/bbox", io, rows, diag_) &&
                        write_detections_csv(ds + "/detections.csv", rows, diag_);
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "rgb", "depth"})
    link_path(cab_src + "/" + f, ds + "/" + f, true, diag_);
  if (!imported) {
    fail("import fr3_cabinet: " + last_problem());
    return;
  }
  for (const bool vo : {false, true}) {
    RealRun rr;
    rr.sequence = "fr3_cabinet";
    rr.odometry = vo ? "vo" : "gt";
    rr.e.name = "fr3_cabinet --odometry " + rr.odometry;
    rr.e.run.odometry = vo ? OdometryInput::kVisual : OdometryInput::kGroundTruth;
    rr.e.run.camera = "fr3";
    if (!vo) {
      rr.e.run.gravity_given = true;  // ground truth is z-up: gravity only for this run
      rr.e.run.gravity_up = Vec3(0, 0, 1);
      rr.note = "--gravity 0,0,1";
    } else {
      rr.note = "gravity from the floor (no accelerometer)";
    }
    if (vo && !opt_.vo) {
      rr.note = "skipped: no visual odometry given";
      real_.push_back(std::move(rr));
      continue;
    }
    rr.ran = true;
    rr.ok = run_one(ds, "real/runs/fr3_cabinet-" + rr.odometry, &rr.e, vo ? opt_.vo : nullptr, false);
    add_real_ate(rr, ds);
    real_.push_back(std::move(rr));
  }
}

void Bench::write_real_csv() {
  CsvTable rt{{"sequence", "odometry", "frames", "keyframes", "landmarks", "obs_per_landmark", "ate_rmse_m",
               "ate_pairs", "ms_per_frame_mean", "ms_per_frame_p99", "fps", "run_dir"},
              {}};
  for (const auto& rr : real_) {
    if (!rr.ok) continue;
    const LatencyStats ls = latency_stats(rr.e.result, true);
    rt.rows.push_back({rr.sequence, rr.odometry, num(rr.e.result.frames), num(rr.e.result.keyframes),
                      num(rr.e.result.landmarks), num(mean_observations(rr.e.result)), num(rr.ate),
                      num(rr.ate_pairs), num(ls.mean_ms), num(ls.p99_ms), num(ls.fps), rel(rr.e)});
  }
  write("real.csv", rt.text());
}

// --- fr2_desk: real boxes, landmarks and odometry ------------------------------
// Runs with priors full and none, each with (a) --odometry gt, (b) the ground
// truth given as odometry.txt (--odometry file), (c) drifting odometry from
// `synth drift` (scale 0.02, yaw 0.02 rad/m, seeds 1..5; --quick: seed 1).
// Datasets: real/fr2_desk (detections.csv, groundtruth.txt), real/fr2_desk-odom-gt
// and real/fr2_desk-drift-s<k> (links to those two plus their odometry.txt).
void Bench::fr2_desk(const std::string& src) {
  std::error_code ec;
  if (!fs::is_directory(src, ec)) {
    RealRun rr;
    rr.sequence = "fr2_desk";
    rr.note = "skipped: " + src + " absent";
    real_.push_back(std::move(rr));
    return;
  }
  const std::string ds = out_ + "/real/fr2_desk";
  if (!fr2_import(src, ds)) return;
  std::vector<TimedPose> gt;
  {
    Diagnostics gd;
    if (!read_tum_trajectory(ds + "/groundtruth.txt", gt, gd) || gt.empty()) {
      gd.print();
      fail("read fr2_desk groundtruth.txt");
      return;
    }
  }
  std::string ds_file;
  std::map<std::uint64_t, std::string> ds_drift;
  fr2_odometry_datasets(src, ds, &ds_file, &ds_drift);

  for (PriorMode pm : {PriorMode::kFull, PriorMode::kNone}) {
    std::vector<Fr2Run> runs;
    Fr2Run a;
    a.priors = pm;
    a.odometry = "gt";
    a.dataset = ds;
    runs.push_back(a);
    Fr2Run b = a;
    b.odometry = "file-gt";
    b.dataset = ds_file;
    runs.push_back(b);
    for (const auto& [seed, d] : ds_drift) {
      Fr2Run c = a;
      c.odometry = "drift";
      c.seed = seed;
      c.dataset = d;
      runs.push_back(c);
    }
    for (auto& r : runs) {
      fr2_configure(r);
      r.ran = true;
      r.ok = run_one(r.dataset, "real/runs/fr2_desk-" + r.key(), &r.e, nullptr, false);
      if (r.ok) fr2_measure(r, gt);
      fr2_.push_back(std::move(r));
    }
  }
  fr2_overview_row();
  write_fr2_csv();
}

/// OA-SLAM's YOLOv5 boxes to ds/detections.csv, groundtruth.txt linked; false
/// (a failed real_ row) when the import fails.
bool Bench::fr2_import(const std::string& src, const std::string& ds) {
  std::error_code ec;
  fs::create_directories(ds, ec);
  ImportOptions io = tum_import_options();
  std::vector<DetectionRow> rows;
  const bool imported = import_oaslam(src + "/detections_yolov5_oaslam.json", io, rows, diag_) &&
                        write_detections_csv(ds + "/detections.csv", rows, diag_);
  link_path(src + "/groundtruth.txt", ds + "/groundtruth.txt", false, diag_);
  if (imported) return true;
  fail("import fr2_desk: " + last_problem());
  RealRun rr;
  rr.sequence = "fr2_desk";
  rr.odometry = "gt";
  rr.ran = true;
  real_.push_back(std::move(rr));
  return false;
}

/// The datasets with an odometry.txt (the detections and ground truth linked):
/// *ds_file with the ground truth as odometry, *ds_drift one per drift seed.
void Bench::fr2_odometry_datasets(const std::string& src, const std::string& ds, std::string* ds_file,
                                  std::map<std::uint64_t, std::string>* ds_drift) {
  auto odom_dataset = [&](const std::string& name) {
    std::error_code ec;
    const std::string d = out_ + "/real/" + name;
    fs::create_directories(d, ec);
    link_path(ds + "/detections.csv", d + "/detections.csv", false, diag_);
    link_path(src + "/groundtruth.txt", d + "/groundtruth.txt", false, diag_);
    return d;
  };
  *ds_file = odom_dataset("fr2_desk-odom-gt");
  {
    std::error_code e2;
    fs::copy_file(src + "/groundtruth.txt", *ds_file + "/odometry.txt", fs::copy_options::overwrite_existing, e2);
    if (e2) fail("copy fr2_desk groundtruth.txt as odometry.txt: " + e2.message());
  }
  fr2_seeds_.clear();
  const int nseeds = opt_.real_seeds > 0 ? opt_.real_seeds : (opt_.quick ? 1 : 5);
  for (int k = 1; k <= nseeds; ++k) fr2_seeds_.push_back(static_cast<std::uint64_t>(k));
  for (const std::uint64_t seed : fr2_seeds_) {
    const std::string d = odom_dataset("fr2_desk-drift-s" + std::to_string(seed));
    synth::DriftOptions dopt;  // scale 0.02, yaw 0.02 rad/m, 0.5 mm / 0.5 mrad per step
    dopt.scale = 0.02;
    dopt.yaw_per_m = 0.02;
    dopt.seed = seed;
    Diagnostics dd;  // the reader's warnings (fr2_desk repeats a timestamp) are the loader's too: shown once
    if (synth::drift_file(src + "/groundtruth.txt", d + "/odometry.txt", dopt, dd)) {
      (*ds_drift)[seed] = d;
    } else {
      for (const auto& x : dd.items()) diag_.error(x.file, x.line, x.message);
      fail("synth drift seed " + std::to_string(seed) + " for fr2_desk");
    }
  }
}

/// The run options of one fr2_desk run: fr2 camera, monocular, z up.
void Bench::fr2_configure(Fr2Run& r) const {
  r.e.run.odometry = r.odometry == "gt" ? OdometryInput::kGroundTruth : OdometryInput::kFile;
  r.e.run.priors = r.priors;
  r.e.run.camera = "fr2";
  r.e.run.depth = false;
  r.e.run.gravity_given = true;
  r.e.run.gravity_up = Vec3(0, 0, 1);
  r.e.run.max_frames = opt_.real_max_frames;
  r.e.name = std::string("fr2_desk --odometry ") + odometry_input_name(r.e.run.odometry) + (r.odometry == "file-gt" ? " (ground truth)" : "") +
             (r.seed ? " (drift seed " + std::to_string(r.seed) + ")" : "") + " --priors " + prior_mode_name(r.priors);
}

/// ATE of the output and of the odometry given, merges, landmarks near the camera path, per-class counts.
void Bench::fr2_measure(Fr2Run& r, const std::vector<TimedPose>& gt) {
  const RunResult& res = r.e.result;
  const std::vector<TimedPose> est = to_timed(res.trajectory);
  const AteStats a = ate(est, gt);
  if (a.valid) r.ate = a.rmse, r.ate_pairs = a.pairs, r.ate_unaligned = a.rmse_unaligned;
  // The odometry's own ATE at the run's frames (the rows the loader matched).
  std::vector<TimedPose> odo;
  if (r.odometry == "gt") {
    odo = gt;
  } else {
    Diagnostics od;
    read_tum_trajectory(r.dataset + "/odometry.txt", odo, od);
  }
  std::vector<std::int64_t> te, to;
  for (const auto& p : est) te.push_back(p.t_ns);
  for (const auto& p : odo) to.push_back(p.t_ns);
  std::vector<TimedPose> odo_at_frames;
  for (const auto& [i, j] : associate(te, to)) odo_at_frames.push_back(odo[j]);
  const AteStats ao = ate(odo_at_frames, gt);
  if (ao.valid) r.odom_ate = ao.rmse, r.odom_pairs = ao.pairs;
  // Merges: summary.json counters.landmarks_merged.
  JsonValue doc;
  std::string jerr, text;
  Diagnostics jd;
  if (read_text_file(r.e.run_dir + "/summary.json", text, jd) && parse_json(text, doc, jerr)) {
    const JsonValue* c = doc.get("counters");
    const JsonValue* m = c ? c->get("landmarks_merged") : nullptr;
    if (m && m->type == JsonValue::Type::kNumber) r.merges = static_cast<long long>(m->number);
  }
  if (r.merges < 0) diag_.warning(r.e.run_dir + "/summary.json", 0, "no counters.landmarks_merged");
  // Landmarks near the camera path, per-class counts (confirmed landmarks = map.csv rows).
  std::size_t near = 0;
  for (const auto& m : res.map) {
    ++r.per_class[m.label];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : res.trajectory) best = std::min(best, (p.T_w_c.t - m.c).norm());
    if (best <= 4.0) ++near;
  }
  if (!res.map.empty()) r.within_4m = static_cast<double>(near) / static_cast<double>(res.map.size());
}

// --- Synthetic scenes with the fr2_desk drift model ----------------------------
// The scenes' own odometry.txt drifts by 5-16 mm (Table I), which is below what
// the objects can resolve: with --odometry gt the same scenes come out at
// 1-6 mm, and a looser odometry noise model moves the poses further from the
// truth, not closer (docs/RESULTS.md, "sixth session"). The drift model of the
// fr2_desk study (2 % scale error, 0.02 rad/m of yaw) is what a wheel or visual
// odometry does over metres; each Table I scene gets it for the same seeds, as
// data/<scene>-s1-f<frames>-drift-s<k> (links to the scene plus its odometry.txt).
void Bench::synthetic_drift() {
  const auto t = Clock::now();
  const int nseeds = opt_.real_seeds > 0 ? opt_.real_seeds : (opt_.quick ? 1 : 5);
  for (const auto& sr : scenes_) {
    if (!sr.in_table1 || sr.dataset.empty()) continue;
    std::vector<TimedPose> gt;
    Diagnostics quiet;
    if (!read_tum_trajectory(sr.dataset + "/groundtruth.txt", gt, quiet)) {
      fail("read " + rel(sr.dataset) + "/groundtruth.txt");
      continue;
    }
    for (int k = 1; k <= nseeds; ++k) {
      const std::uint64_t seed = static_cast<std::uint64_t>(k);
      const std::string d = sr.dataset + "-drift-s" + std::to_string(seed);
      std::error_code ec;
      fs::create_directories(d, ec);
      for (const auto& entry : fs::directory_iterator(sr.dataset, ec)) {
        const std::string name = entry.path().filename().string();
        if (name != "odometry.txt") link_path(entry.path().string(), d + "/" + name, true, diag_);
      }
      synth::DriftOptions dopt;
      dopt.scale = 0.02;
      dopt.yaw_per_m = 0.02;
      dopt.seed = seed;
      Diagnostics dd;
      if (!synth::drift_file(sr.dataset + "/groundtruth.txt", d + "/odometry.txt", dopt, dd)) {
        for (const auto& x : dd.items()) diag_.error(x.file, x.line, x.message);
        fail("synth drift seed " + std::to_string(seed) + " for " + sr.scene);
        continue;
      }
      std::vector<TimedPose> odo;
      const bool have_odo = read_tum_trajectory(d + "/odometry.txt", odo, quiet);
      const AteStats ao = have_odo ? ate(odo, gt) : AteStats{};
      for (PriorMode m : {PriorMode::kFull, PriorMode::kNone}) {
        DriftRun r;
        r.scene = sr.scene;
        r.dataset = d;
        r.seed = seed;
        r.priors = m;
        r.odom_ate = ao.valid ? ao.rmse : kNaN;
        r.e.run.odometry = OdometryInput::kFile;  // as Table I
        r.e.run.association = AssociationMode::kFull;
        r.e.run.solve = SolveMode::kOnline;
        r.e.run.priors = m;
        r.ok = run_one(d, "runs/drift/" + sr.scene + "-s" + std::to_string(seed) + "/" + prior_mode_name(m), &r.e,
                       nullptr, true);
        drift_.push_back(std::move(r));
      }
    }
  }
  CsvTable c{{"scene", "seed", "priors", "odometry_ate_rmse_m", "ate_rmse_m", "ratio", "iou3d", "centroid_err_m",
              "size_err_m", "tp", "fp", "fn", "run_dir", "dataset"},
             {}};
  for (const auto& r : drift_) {
    if (!r.ok) continue;
    const EvalResult& v = r.e.eval;
    const double ratio = v.ate.valid && r.odom_ate > kExactOdometryAte ? v.ate.rmse / r.odom_ate : kNaN;
    c.rows.push_back({r.scene, std::to_string(r.seed), prior_mode_name(r.priors), num(r.odom_ate),
                      v.ate.valid ? num(v.ate.rmse) : "", num(ratio), v.tp ? num(v.iou3d_mean) : "",
                      v.tp ? num(v.centroid_err_mean_m) : "", v.tp ? num(v.size_err_mean_m) : "", num(v.tp),
                      num(v.fp), num(v.fn), rel(r.e), rel(r.dataset)});
  }
  write("drift.csv", c.text());
  section_s_["drift"] = seconds_since(t);
}

std::string Bench::drift_report() const {
  if (drift_.empty()) return "";
  std::string md = "## Synthetic scenes with the fr2_desk drift model\n\n";
  md += "The Table I scenes (same datasets and settings: depth on, full association, online), with `odometry.txt` "
        "replaced by `objslam synth drift --trajectory groundtruth.txt --scale 0.02 --yaw-per-m 0.02 --seed N` "
        "(the model of the fr2_desk study below), seeds 1..N. The scenes' own odometry drifts by only 5-16 mm "
        "(Table I), at the floor of what the objects resolve. *ratio* = ATE / odometry ATE (target <= 0.7). Mean "
        "+- sample std over the seeds; CSV: `drift.csv`.\n\n";
  md += "| scene | priors | seeds | odometry ATE (m) | ATE (m) | ratio | 3D IoU | centroid err (m) | size err (m) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> scenes;
  for (const auto& r : drift_)
    if (std::find(scenes.begin(), scenes.end(), r.scene) == scenes.end()) scenes.push_back(r.scene);
  auto mean_std = [](const std::vector<double>& v, int digits) {
    if (v.empty()) return std::string("n/a");
    double m = 0, q = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) q += (x - m) * (x - m);
    const double sd = v.size() > 1 ? std::sqrt(q / static_cast<double>(v.size() - 1)) : 0.0;
    return fmt(m, digits) + " +- " + fmt(sd, digits);
  };
  for (const auto& sc : scenes) {
    for (PriorMode m : {PriorMode::kFull, PriorMode::kNone}) {
      std::vector<double> odo, a, ratio, iou, cen, size;
      for (const auto& r : drift_) {
        if (r.scene != sc || r.priors != m || !r.ok || !r.e.eval.ate.valid) continue;
        const EvalResult& v = r.e.eval;
        odo.push_back(r.odom_ate);
        a.push_back(v.ate.rmse);
        if (r.odom_ate > kExactOdometryAte) ratio.push_back(v.ate.rmse / r.odom_ate);
        if (v.tp) iou.push_back(v.iou3d_mean), cen.push_back(v.centroid_err_mean_m), size.push_back(v.size_err_mean_m);
      }
      md += "| " + sc + " | " + prior_mode_name(m) + " | " + std::to_string(a.size()) + " | " + mean_std(odo, 4) +
            " | " + mean_std(a, 4) + " | " + mean_std(ratio, 2) + " | " + mean_std(iou, 3) + " | " +
            mean_std(cen, 3) + " | " + mean_std(size, 3) + " |\n";
    }
  }
  md += "\n";
  return md;
}

/// The overview table (real.csv) keeps one fr2_desk row: ground truth, priors full.
void Bench::fr2_overview_row() {
  for (const auto& r : fr2_) {
    if (r.odometry != "gt" || r.priors != PriorMode::kFull) continue;
    RealRun rr;
    rr.sequence = "fr2_desk";
    rr.odometry = "gt";
    rr.note = "monocular, --gravity 0,0,1";
    rr.ran = r.ran;
    rr.ok = r.ok;
    rr.e = r.e;
    rr.ate = r.ate;
    rr.ate_pairs = r.ate_pairs;
    real_.push_back(std::move(rr));
  }
}

void Bench::write_fr2_csv() {
  CsvTable t{{"sequence", "priors", "odometry", "seed", "frames", "keyframes", "landmarks", "landmark_capacity",
              "paper_objects", "merges",
              "within_4m_share", "odometry_ate_m", "odometry_ate_pairs", "ate_rmse_m", "ate_pairs", "ate_ratio",
              "ate_unaligned_m", "ms_per_frame_mean", "dataset", "run_dir"},
             {}};
  CsvTable c{{"priors", "odometry", "seed", "label", "landmarks", "run_dir"}, {}};
  for (const auto& r : fr2_) {
    if (!r.ok) continue;
    const LatencyStats ls = latency_stats(r.e.result, true);
    t.rows.push_back({"fr2_desk", prior_mode_name(r.priors), r.odometry, r.seed ? std::to_string(r.seed) : "",
                      num(r.e.result.frames), num(r.e.result.keyframes), num(r.e.result.map.size()),
                      num(cap::kMaxLandmarks), std::to_string(kPaperFr2Objects), r.merges >= 0 ? std::to_string(r.merges) : "",
                      num(r.within_4m), num(r.odom_ate), num(r.odom_pairs), num(r.ate), num(r.ate_pairs),
                      num(fr2_ratio(r)), num(r.ate_unaligned), num(ls.mean_ms), rel(r.dataset), rel(r.e)});
    for (const auto& [label, n] : r.per_class)
      c.rows.push_back({prior_mode_name(r.priors), r.odometry, r.seed ? std::to_string(r.seed) : "", label,
                        std::to_string(n), rel(r.e)});
  }
  write("real_fr2.csv", t.text());
  write("real_fr2_classes.csv", c.text());
}

// --- Plots ----------------------------------------------------------------------
void Bench::plots() {
  auto png = [&](const std::string& rel_png, bool ok) {
    if (ok) res_->files.push_back(rel_png);
  };
  std::vector<const Experiment*> lat_runs;
  for (const auto& sr : scenes_) {
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      const std::size_t k = static_cast<std::size_t>(m);
      if (!sr.ok[k]) continue;
      const std::string f = "topdown_" + sr.scene + "_" + prior_mode_name(m) + ".png";
      png(f, plot_top_down(out_ + "/" + f, sr.dataset, sr.runs[k], diag_));
    }
    const std::size_t kn = static_cast<std::size_t>(PriorMode::kNone), kf = static_cast<std::size_t>(PriorMode::kFull);
    if (sr.ok[kf] && sr.in_table1) lat_runs.push_back(&sr.runs[kf]);
    if (sr.ok[kn] && sr.ok[kf]) {
      LinePlot p;
      p.title = "3D IoU error over time, " + sr.scene + " (mean +- std over matched objects)";
      p.x_label = "seconds since the object's first snapshot";
      p.y_label = "1 - IoU";
      p.y_include_zero = true;
      Series a = mean_std_series(sr.runs[kn].eval.curves, 0.5);
      a.name = "without priors";
      Series b = mean_std_series(sr.runs[kf].eval.curves, 0.5);
      b.name = "ours (priors full)";
      p.series = {a, b};
      const std::string f = "iou_error_" + sr.scene + ".png";
      png(f, write_line_plot_png(out_ + "/" + f, p, diag_));
    }
  }
  if (!lat_runs.empty()) png("latency_tum.png", plot_latency(out_ + "/latency_tum.png", lat_runs, diag_));
  if (long_ok_) {
    png("latency_long.png", plot_latency(out_ + "/latency_long.png", {&long_}, diag_));
    png("topdown_long.png", plot_top_down(out_ + "/topdown_long.png", long_ds_, long_, diag_));
  }
  for (const auto& sr : sparse_) {
    if (!sr.ok || sr.seed != 1) continue;
    const std::string f = "topdown_" + opt_.sparse_scene + "_s1_" +
                          (sr.solve == SolveMode::kOnline ? "online" : "batch") + "_" + prior_mode_name(sr.priors) + ".png";
    png(f, plot_top_down(out_ + "/" + f, sr.dataset, sr.e, diag_));
  }
  for (const auto& r : fr2_) {
    // The ground-truth-odometry runs, landmarks labelled with their class.
    if (!r.ok || r.odometry != "gt") continue;
    Diagnostics quiet;  // no objects.csv for real data
    TopDownStyle style;
    style.width = 1600;
    style.height = 1200;
    style.label_ids = false;
    style.label_scale = 0.45;
    style.view_around_trajectory_m = 1.0;
    const std::string f = std::string("topdown_real_fr2_desk_gt_") + prior_mode_name(r.priors) + ".png";
    png(f, plot_run_top_down(out_ + "/" + f,
                             "fr2_desk, real YOLOv5 boxes, --odometry gt --priors " + std::string(prior_mode_name(r.priors)) +
                                 ": " + std::to_string(r.e.result.map.size()) + " landmarks",
                             r.dataset, r.e.run_dir, r.e.result.trajectory, nullptr, quiet, style));
  }
  for (const auto& rr : real_) {
    if (!rr.ok || rr.sequence == "fr2_desk") continue;  // fr2_desk: drawn above
    Diagnostics quiet;  // no objects.csv for real data
    const std::string f = "topdown_real_" + rr.sequence + "_" + rr.odometry + ".png";
    png(f, plot_top_down(out_ + "/" + f, out_ + "/real/" + rr.sequence, rr.e, quiet));
  }
}

// --- Report ----------------------------------------------------------------------
namespace {
std::string joined(const char* const (&v)[3], const char* sep) {
  return std::string(v[0]) + sep + v[1] + sep + v[2];
}
const char* paper_tum(const std::string& scene, bool iou) {
  for (std::size_t s = 0; s < 3; ++s)
    if (scene == kPaper.tum_scene[s]) return iou ? kPaper.tum_iou[s] : kPaper.tum_centroid_m[s];
  return "-";
}
/// "IoU / centroid / size" of the paper's Table III, without priors (k = 0) or ours (k = 1).
std::string paper_rscan(std::size_t k) {
  return std::string(kPaper.rscan_iou[k]) + " / " + kPaper.rscan_centroid_m[k] + " / " + kPaper.rscan_size_m[k];
}
}  // namespace

std::string Bench::report() const {
  std::string md = report_intro();
  md += table1_report();
  md += drift_report();
  md += table2_report();
  md += table3_report();
  md += short_arc_report();
  md += table4_report();
  md += runtime_report();
  md += priors_report();
  md += real_data_report();
  md += "## Files\n\n";
  md += "Plots: `topdown_<scene>_<priors>.png` (ground-truth boxes, estimated ellipses, trajectories), "
        "`iou_error_<scene>.png` (1 - 3D IoU over time since each object's first snapshot, mean +- std over the "
        "matched objects, with and without priors), `latency_tum.png`, `latency_long.png`. Runs: `runs/`, "
        "datasets: `data/` (generated, reused by a later bench with the same settings).\n";
  return md;
}

std::string Bench::report_intro() const {
  std::string md = "# objslam bench paper\n\n";
  md += "Date: " + io::utc_now("%Y-%m-%d %H:%M UTC") + ". Machine: " + machine_description() + ". Runs one after another in one thread; wall-clock timing.\n\n";
  char cfg[512];
  std::snprintf(cfg, sizeof cfg,
                "Configuration: %s, frames scale %.3g, Table III seeds %d (%d frames each), long run %d frames. "
                "Total bench time %.0f s, of which %.0f s generating datasets (a later bench reuses them).\n\n",
                opt_.quick ? "--quick" : "default", scale_, seeds_, sparse_frames_, long_frames_,
                seconds_since(t0_), gen_s_);
  md += cfg;
  if (!opt_.params.empty()) {
    md += "Core parameters set for every run (`--param`):";
    for (const auto& [k, v] : opt_.params) md += " `" + k + "=" + fmt(v, 6) + "`";
    md += ".\n\n";
  }
  md += "**The data differ from the paper's.** All object scenes are synthetic analogues (`objslam synth`: named "
        "scenes `fr1-like`, `fr2-like`, `fr3-like`, `3rscan-like`) with simulated detector noise, misses, label "
        "confusion and false positives, and a drifting `odometry.txt`; the paper used real TUM RGB-D / 3RScan "
        "sequences with YOLO detections. The paper's figures are quoted beside ours only as an orientation. "
        "Metrics: docs/EVAL.md (TP: label-exact match within 1 m of centroid distance, Hungarian; 3D IoU, "
        "centroid and size error are means over TPs; ATE after Horn alignment).\n\n";
  if (!failures_.empty()) {
    md += "**Failed steps** (see the diagnostics):\n";
    for (const auto& f : failures_) md += "- " + f + "\n";
    md += "\n";
  }
  return md;
}

std::string Bench::table1_report() const {
  std::string md = "## Table I analogue: full pipeline on TUM-like scenes\n\n";
  md += "Tracker (SORT) + LSAP association, online solver, depth on, odometry from the scene's drifting "
        "`odometry.txt` (`--odometry file`), seed 1. *Odometry ATE* is the ATE of the `odometry.txt` input itself "
        "(the reference the pipeline starts from). Paper (TUM, ours): 3D IoU " + joined(kPaper.tum_iou, " / ") +
        ", centroid error " + joined(kPaper.tum_centroid_m, " / ") + " m on fr1 / fr2 / fr3.\n\n";
  md += "| scene | frames | priors | 3D IoU | centroid err (m) | size err (m) | ATE (m) | odometry ATE (m) | "
        "paper 3D IoU | paper centroid (m) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& sr : scenes_) {
    if (!sr.in_table1) continue;
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      const std::size_t k = static_cast<std::size_t>(m);
      if (!sr.ok[k]) {
        md += "| " + sr.scene + " | " + std::to_string(sr.frames) + " | " + prior_mode_name(m) + " | failed | | | | | | |\n";
        continue;
      }
      const EvalResult& r = sr.runs[k].eval;
      const bool full = m == PriorMode::kFull;
      md += "| " + sr.scene + " | " + std::to_string(sr.frames) + " | " + (full ? "full (ours)" : "none") + " | " +
            ms_or_na(r.tp > 0, r.iou3d_mean) + " | " + ms_or_na(r.tp > 0, r.centroid_err_mean_m) + " | " +
            ms_or_na(r.tp > 0, r.size_err_mean_m) + " | " + ms_or_na(r.ate.valid, r.ate.rmse, 4) + " | " +
            fmt(sr.odom_ate, 4) + " | " + (full ? paper_tum(sr.scene, true) : "-") + " | " +
            (full ? paper_tum(sr.scene, false) : "-") + " |\n";
    }
  }
  md += "\nCSV: `table1.csv` (with run folders; each holds `eval.json`).\n\n";
  md += "Does the map improve as it sees more? Mean 1 - IoU of the " + std::to_string(IouTrend::kTrendObjects) +
        " most observed TPs over the first second after each was first seen, and of each one's last snapshot "
        "(the paper's IoU-error-over-time figure; `iou_error_<scene>.png`; target last <= 0.7x first):\n\n"
        "| scene | priors | objects | first second | last | last / first |\n|---|---|---|---|---|---|\n";
  for (const auto& sr : scenes_) {
    if (!sr.in_table1) continue;
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      const std::size_t k = static_cast<std::size_t>(m);
      if (!sr.ok[k] || !sr.runs[k].eval.iou_trend.valid) continue;
      const IouTrend& t = sr.runs[k].eval.iou_trend;
      md += "| " + sr.scene + " | " + prior_mode_name(m) + " | " + std::to_string(t.objects) + " | " +
            fmt(t.first_second) + " | " + fmt(t.last) + " | " + fmt(t.ratio(), 2) + " |\n";
    }
  }
  md += "\n";
  return md;
}

std::string Bench::table2_report() const {
  std::string md = "## Table II analogue: TP / FP / FN per scene\n\n";
  md += "| scene | GT objects | priors | TP | FP | FN | precision | recall |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& sr : scenes_) {
    if (!sr.in_table1) continue;
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      const std::size_t k = static_cast<std::size_t>(m);
      if (!sr.ok[k]) continue;
      const EvalResult& r = sr.runs[k].eval;
      md += "| " + sr.scene + " | " + std::to_string(sr.gt_objects) + " | " + prior_mode_name(m) + " | " +
            std::to_string(r.tp) + " | " + std::to_string(r.fp) + " | " + std::to_string(r.fn) + " | " +
            fmt(r.precision) + " | " + fmt(r.recall) + " |\n";
    }
  }
  md += "\nFP counts every confirmed landmark without a ground-truth match (duplicates, detector false positives, "
        "confused labels). The paper's Table II counts " + std::to_string(kPaperFr2Objects) +
        " ground-truth objects in fr2; its other counts are not comparable with synthetic scenes. CSV: `table2.csv`.\n\n";
  return md;
}

std::string Bench::table3_report() const {
  std::string md =
      "## Table III analogue: sparse " + opt_.sparse_scene + " scenes, oracle association, ground-truth odometry\n\n";
  md += "`--odometry gt --association oracle`, " + std::to_string(sparse_frames_) +
        " frames at 1 Hz per scene, seeds 1.." + std::to_string(seeds_) +
        "; mean +- sample std over seeds of each run's mean over TPs (runs without a TP are left out of the "
        "means; TP/FP/FN are totals). Paper (3RScan, online): centroid " + kPaper.rscan_centroid_m[0] + " -> " +
        kPaper.rscan_centroid_m[1] + " m, size " + kPaper.rscan_size_m[0] + " -> " + kPaper.rscan_size_m[1] +
        " m, 3D IoU " + kPaper.rscan_iou[0] + " -> " + kPaper.rscan_iou[1] + " (without priors -> ours).\n\n";
  md += "| solver | priors | seeds (with TP) | TP / FP / FN | 3D IoU | centroid err (m) | size err (m) | paper "
        "(IoU / centroid / size) |\n|---|---|---|---|---|---|---|---|\n";
  for (SolveMode solve : {SolveMode::kOnline, SolveMode::kBatch}) {
    for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
      const SparseAggregate a = aggregate_sparse(sparse_, solve, m);
      std::string paper = "-";
      if (solve == SolveMode::kOnline) paper = paper_rscan(m == PriorMode::kNone ? 0 : 1);
      md += std::string("| ") + (solve == SolveMode::kOnline ? "online" : "batch") + " | " +
            (m == PriorMode::kFull ? "full (ours)" : "none") + " | " + std::to_string(a.n) + " (" +
            std::to_string(a.iou.size()) + ") | " + std::to_string(a.tp) + " / " + std::to_string(a.fp) + " / " +
            std::to_string(a.fn) + " | " + fmt(mean_of(a.iou)) + " +- " + fmt(std_of(a.iou)) + " | " +
            fmt(mean_of(a.cen)) + " +- " + fmt(std_of(a.cen)) + " | " + fmt(mean_of(a.siz)) + " +- " +
            fmt(std_of(a.siz)) + " | " + paper + " |\n";
    }
  }
  md += "\nCSV: `table3.csv` (aggregated), `table3_runs.csv` (every seed).\n\n";
  return md;
}

std::string Bench::table4_report() const {
  std::string md = "## Table IV analogue: ablation of the priors (N / O / S / F)\n\n";
  md += "N: no priors, O: orientation prior only, S: size prior only, F: all priors (size, orientation, "
        "centroid). Same runs and configuration as Table I.\n\n";
  md += "| scene | ablation | TP | FP | FN | 3D IoU | centroid err (m) | size err (m) | ATE (m) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& sr : scenes_) {
    if (!sr.in_ablation) continue;
    for (PriorMode m : kAllPriors) {
      const std::size_t k = static_cast<std::size_t>(m);
      if (!sr.ok[k]) continue;
      const EvalResult& r = sr.runs[k].eval;
      md += "| " + sr.scene + " | " + prior_letter(m) + " | " + std::to_string(r.tp) + " | " + std::to_string(r.fp) +
            " | " + std::to_string(r.fn) + " | " + ms_or_na(r.tp > 0, r.iou3d_mean) + " | " +
            ms_or_na(r.tp > 0, r.centroid_err_mean_m) + " | " + ms_or_na(r.tp > 0, r.size_err_mean_m) + " | " +
            ms_or_na(r.ate.valid, r.ate.rmse, 4) + " |\n";
    }
  }
  md += "\nCSV: `table4.csv`.\n\n";
  return md;
}

std::string Bench::runtime_report() const {
  std::string md = "## Runtime\n\n";
  md += "Per-frame wall-clock time of each stage (ms) from `timing.csv` of the runs (ours, priors full). "
        "*odometry* includes reading and decoding the images for the dataset replay; *detection* is the replay "
        "of detections.csv; *fps* = 1000 / mean total.\n\n";
  md += "| run | frames | stage | mean (ms) | p50 (ms) | p99 (ms) | max (ms) |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<std::string, const Experiment*>> timed;
  for (const auto& sr : scenes_) {
    const std::size_t kf = static_cast<std::size_t>(PriorMode::kFull);
    if (sr.ok[kf] && sr.in_table1) timed.emplace_back(sr.scene + " (RGB-D)", &sr.runs[kf]);
  }
  if (long_ok_) timed.emplace_back(opt_.long_scene + " long (monocular)", &long_);
  for (const auto& [name, e] : timed) {
    for (const auto& s : stage_stats(e->result))
      md += "| " + name + " | " + std::to_string(e->result.frames) + " | " + s.stage + " | " + fmt(s.mean) + " | " +
            fmt(s.p50) + " | " + fmt(s.p99) + " | " + fmt(s.max) + " |\n";
  }
  md += std::string("\nLatency of the core (association + optimisation) over the sequence: p99 over the first 10% "
                   "vs the last 10% of the frames. The paper's system slowed from ") +
        kPaper.rate_hz[0] + " Hz to " + kPaper.rate_hz[1] + " Hz as its graph grew (" + kPaper.rate_hz[2] + "); a bounded window must keep the ratio near 1.\n\n";
  md += "| run | frames | core mean (ms) | core p99 (ms) | first 10% p99 (ms) | last 10% p99 (ms) | last/first | "
        "all-stage fps |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, e] : timed) {
    const LatencyStats ls = latency_stats(e->result);
    md += "| " + name + " | " + std::to_string(e->result.frames) + " | " + fmt(ls.mean_ms) + " | " + fmt(ls.p99_ms) +
          " | " + fmt(ls.first10_p99_ms) + " | " + fmt(ls.last10_p99_ms) + " | " +
          fmt(ls.first10_p99_ms > 0 ? ls.last10_p99_ms / ls.first10_p99_ms : kNaN, 2) + " | " + fmt(ls.fps, 1) +
          " |\n";
  }
  if (long_ok_) md += long_run_deciles_report();
  md += "\nThe long run uses a scene generated without images (`--no-images`), hence monocular (`--depth off` "
        "implied): rendering 2400 RGB-D frames would dominate the bench's time, and the core's per-frame work "
        "(association, optimisation) does not depend on where the detections come from. CSV: `runtime.csv`, "
        "`latency.csv`, `latency_long.csv` (per frame), `latency_deciles.csv`; plots `latency_long.png`, `latency_tum.png`.\n\n";
  return md;
}

std::string Bench::long_run_deciles_report() const {
  const auto parts = deciles(core_ms(long_.result));
  std::string md =
      "\nCore time of the long run in ten consecutive parts of the sequence (graph growing from left to right):"
      "\n\n| part | frames | mean (ms) | p99 (ms) |\n|---|---|---|---|\n";
  for (std::size_t d = 0; d < parts.size(); ++d)
    md += "| " + std::to_string(d + 1) + " | " + std::to_string(parts[d].first) + "-" +
          std::to_string(parts[d].first + parts[d].n - 1) + " | " + fmt(parts[d].mean) + " | " + fmt(parts[d].p99) +
          " |\n";
  md += "\nFrame times are wall-clock on a machine shared with other jobs (2 cores), so single-frame p99 values "
        "carry scheduling noise; the first part also holds fewer landmarks while the map fills.\n";
  return md;
}

std::string Bench::priors_report() const {
  std::string md = "## Priors evaluation (shipped COCO-80 table vs the generated objects)\n\n";
  synth::SceneSpec spec;
  synth::named_scene(opt_.sparse_scene, &spec);
  md += "The synthetic objects' sizes are drawn around the same table (each dimension uniform in prior x [1 - j, 1 + j], "
        "j = " + fmt(spec.size_jitter, 2) + ", so an expected MRE of about j / 2 = " + fmt(50 * spec.size_jitter, 1) +
        "%), so this mostly checks the evaluation machinery, not the LLM. Paper: MRE " + kPaper.priors_mre[0] +
        " (3RScan) / " + kPaper.priors_mre[1] + " (TUM); orientation strict " + kPaper.priors_strict[0] + " / " +
        kPaper.priors_strict[1] + ", weighted " + kPaper.priors_weighted[0] + " / " + kPaper.priors_weighted[1] +
        ".\n\n";
  md += "| objects of | objects | MRE | volume > prior | orientation strict | orientation weighted | paper MRE | "
        "paper strict / weighted |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [g, pe] : priors_) {
    const std::size_t p = g == opt_.sparse_scene ? 0 : 1;  // 3RScan's figures or TUM's
    md += "| " + g + " | " + std::to_string(pe.objects) + " | " + fmt(100 * pe.mre, 1) + "% | " +
          fmt(100 * pe.volume_exceed_share, 1) + "% | " + fmt(100 * pe.orientation_strict, 1) + "% | " +
          fmt(100 * pe.orientation_weighted, 1) + "% | " + kPaper.priors_mre[p] + " | " + kPaper.priors_strict[p] +
          " / " + kPaper.priors_weighted[p] + " |\n";
  }
  md += "\nPer category (MRE):\n\n| objects of | label | n | MRE |\n|---|---|---|---|\n";
  for (const auto& [g, pe] : priors_)
    for (const auto& [label, ce] : pe.per_category)
      md += "| " + g + " | " + label + " | " + std::to_string(ce.n) + " | " + fmt(100 * ce.mre, 1) + "% |\n";
  md += "\nCSV: `priors_eval.csv`, `priors_eval_categories.csv`.\n\n";
  return md;
}

std::string Bench::real_data_report() const {
  std::string md = "## Real data (../shared)\n\n";
  if (!real_skipped_.empty()) return md + "Skipped: " + real_skipped_ + ".\n\n";
  md += "No ground-truth objects exist for these sequences: object metrics are n/a. ATE against the TUM ground "
        "truth (Horn-aligned); with `--odometry gt` it only shows what the optimisation does to the given poses. "
        "fr3_cabinet: EllipsoidSLAM's boxes (imported with `import_ellipsoid`), 58 real RGB-D frames, camera "
        "fr3; gravity `--gravity 0,0,1` only in the ground-truth-odometry run (the VO run's world is the first "
        "camera, so its up direction comes from the floor). fr2_desk: OA-SLAM's YOLOv5 detections "
        "(`import_oaslam`), 2965 frames without images, camera fr2, monocular initialisation, `--gravity 0,0,1`; "
        "this table holds its `--odometry gt --priors full` run, the next section all of them.\n\n";
  md += "| sequence | odometry | note | frames | keyframes | landmarks | obs / landmark | ATE (m) | ms / frame "
        "(mean) | ms / frame (p99) | fps |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& rr : real_) {
    if (!rr.ok) {
      md += "| " + rr.sequence + " | " + (rr.odometry.empty() ? "-" : rr.odometry) + " | " +
            (rr.ran ? "failed" : rr.note) + " | | | | | | | | |\n";
      continue;
    }
    const LatencyStats ls = latency_stats(rr.e.result, true);
    md += "| " + rr.sequence + " | " + rr.odometry + " | " + rr.note + " | " + std::to_string(rr.e.result.frames) +
          " | " + std::to_string(rr.e.result.keyframes) + " | " + std::to_string(rr.e.result.landmarks) + " | " +
          fmt(mean_observations(rr.e.result), 1) + " | " + fmt(rr.ate, 4) + " | " + fmt(ls.mean_ms) + " | " +
          fmt(ls.p99_ms) + " | " + fmt(ls.fps, 1) + " |\n";
  }
  md += "\nCSV: `real.csv`.\n\n";
  md += fr2_report();
  return md;
}

std::string Bench::fr2_report() const {
  std::string md = "### fr2_desk: landmarks and odometry (real YOLOv5 boxes, monocular)\n\n";
  if (fr2_.empty()) return md + "Not run (see above).\n\n";
  std::string seeds;
  for (const auto s : fr2_seeds_) seeds += (seeds.empty() ? "" : ",") + std::to_string(s);
  md += "Camera fr2, `--depth off --gravity 0,0,1`, priors full and none, with three odometry inputs: *gt* "
        "(`--odometry gt`), *file-gt* (the ground truth copied to `odometry.txt`, `--odometry file`: must match *gt*) "
        "and *drift* (`objslam synth drift --scale 0.02 --yaw-per-m 0.02 --seed N`, 0.5 mm / 0.5 mrad noise per "
        "step, seeds " + seeds + ", `--odometry file`). *Landmarks*: confirmed landmarks (map.csv rows) against the "
        "paper's " + std::to_string(kPaperFr2Objects) + " ground-truth objects in fr2 (its Table II; the objects "
        "themselves are not public, so no TP/FP). *Merges*: summary.json `counters.landmarks_merged`. *Within 4 m*: "
        "share of landmarks whose centre is at most 4 m from the nearest camera position of the run's trajectory "
        "(landmarks far from every view are typically monocular depth failures). *Odometry ATE*: the odometry given "
        "to the run, at the run's frames; *ATE*: the run's `trajectory.txt`; both vs `groundtruth.txt`, Horn-aligned "
        "(rigid, no scale); *ratio* = ATE / odometry ATE (n/a for exact odometry); *unaligned*: the run's RMSE "
        "without the alignment (its frame is the ground truth's: with exact odometry, how far the objects moved the "
        "given poses). *(capacity)*: the map holds "
        "its maximum of " + std::to_string(cap::kMaxLandmarks) + " landmarks (`cap::kMaxLandmarks`), so the count "
        "says the map filled up, not how many objects were found.\n\n";
  md += "| priors | odometry | seed | frames | landmarks (paper 29) | merges | within 4 m | odometry ATE (m) | ATE (m) "
        "| ratio | unaligned (m) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : fr2_) {
    const std::string seed = r.seed ? std::to_string(r.seed) : "-";
    if (!r.ok) {
      md += std::string("| ") + prior_mode_name(r.priors) + " | " + r.odometry + " | " + seed + " | failed | | | | | | | |\n";
      continue;
    }
    md += std::string("| ") + prior_mode_name(r.priors) + " | " + r.odometry + " | " + seed + " | " +
          std::to_string(r.e.result.frames) + " | " + std::to_string(r.e.result.map.size()) +
          (r.e.result.map.size() >= cap::kMaxLandmarks ? " (capacity)" : "") + " | " +
          (r.merges >= 0 ? std::to_string(r.merges) : std::string("n/a")) + " | " +
          (std::isfinite(r.within_4m) ? fmt(100 * r.within_4m, 1) + "%" : std::string("n/a")) + " | " +
          ms_or_na(std::isfinite(r.odom_ate), r.odom_ate, 4) + " | " + ms_or_na(std::isfinite(r.ate), r.ate, 4) +
          " | " + ms_or_na(std::isfinite(fr2_ratio(r)), fr2_ratio(r), 2) + " | " +
          ms_or_na(std::isfinite(r.ate_unaligned), r.ate_unaligned, 4) + " |\n";
  }
  // Drift: mean +- std over seeds.
  md += "\nDrifting odometry over seeds " + seeds + " (mean +- sample std; *better* = seeds whose output ATE is below "
        "the odometry's):\n\n| priors | seeds | landmarks | odometry ATE (m) | ATE (m) | ratio | better |\n"
        "|---|---|---|---|---|---|---|\n";
  for (PriorMode pm : {PriorMode::kFull, PriorMode::kNone}) {
    std::vector<double> lm, oa, a, ra;
    std::size_t better = 0;
    for (const auto& r : fr2_) {
      if (!r.ok || r.priors != pm || r.odometry != "drift") continue;
      lm.push_back(static_cast<double>(r.e.result.map.size()));
      if (std::isfinite(r.odom_ate)) oa.push_back(r.odom_ate);
      if (std::isfinite(r.ate)) a.push_back(r.ate);
      if (std::isfinite(fr2_ratio(r))) {
        ra.push_back(fr2_ratio(r));
        if (fr2_ratio(r) < 1) ++better;
      }
    }
    md += std::string("| ") + prior_mode_name(pm) + " | " + std::to_string(lm.size()) + " | " + fmt(mean_of(lm), 1) +
          " +- " + fmt(std_of(lm), 1) + " | " + fmt(mean_of(oa), 4) + " +- " + fmt(std_of(oa), 4) + " | " +
          fmt(mean_of(a), 4) + " +- " + fmt(std_of(a), 4) + " | " + fmt(mean_of(ra), 2) + " +- " + fmt(std_of(ra), 2) +
          " | " + std::to_string(better) + " / " + std::to_string(ra.size()) + " |\n";
  }
  // Per-class counts: the gt runs and the first drift seed.
  std::vector<const Fr2Run*> cols;
  for (const auto& r : fr2_)
    if (r.ok && (r.odometry == "gt" || (r.odometry == "drift" && !fr2_seeds_.empty() && r.seed == fr2_seeds_[0])))
      cols.push_back(&r);
  std::map<std::string, int> labels;
  for (const auto* r : cols)
    for (const auto& [l, n] : r->per_class) labels[l] += n;
  md += "\nLandmarks per class (confirmed; `real_fr2_classes.csv` has every run):\n\n| class |";
  std::string sep = "|---|";
  for (const auto* r : cols) {
    md += std::string(" ") + r->odometry + (r->seed ? " s" + std::to_string(r->seed) : std::string()) + ", " +
          prior_mode_name(r->priors) + " |";
    sep += "---|";
  }
  md += "\n" + sep + "\n";
  for (const auto& [l, total] : labels) {
    md += "| " + l + " |";
    for (const auto* r : cols) {
      const auto it = r->per_class.find(l);
      md += " " + std::to_string(it == r->per_class.end() ? 0 : it->second) + " |";
    }
    md += "\n";
  }
  md += "| **total** |";
  for (const auto* r : cols) md += " " + std::to_string(r->e.result.map.size()) + " |";
  md += "\n\n";
  for (const auto& r : fr2_)
    if (r.ok && r.odometry == "gt")
      md += std::string("![fr2_desk --odometry gt --priors ") + prior_mode_name(r.priors) + "](topdown_real_fr2_desk_gt_" +
            prior_mode_name(r.priors) + ".png)\n\n";
  md += "CSV: `real_fr2.csv` (one row per run), `real_fr2_classes.csv`; plots `topdown_real_fr2_desk_gt_full.png`, "
        "`topdown_real_fr2_desk_gt_none.png` (top-down map, landmark ellipses labelled with their class, ground-truth "
        "trajectory); datasets `real/fr2_desk*/`, runs `real/runs/fr2_desk-*`.\n\n";
  return md;
}

std::string Bench::short_arc_report() const {
  std::string md = "## Sparse short arcs: objects seen in few views\n\n";
  md += "`objslam synth --scene " + opt_.sparse_scene +
        " --frames 12 --set orbit_sweep=A` with A = 0.4 .. 0.9 rad by seed (seeds 1.." + std::to_string(seeds_) +
        "), `--odometry gt --association oracle`, online. An object is *recovered* when it is a TP. Objects are "
        "split by the frames the detector saw them in: one never detected cannot be mapped, and one seen in a "
        "single frame is below the confirmation rule (`frontend.confirm_min_obs_depth` = 2). Metrics are means "
        "over all TPs of all seeds.\n\n";
  md += "| priors | GT objects | seen in 0 / 1 / >= 2 frames | recovered (all) | recovered of seen >= 2 | FP | 3D IoU | "
        "centroid err (m) | size err (m) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (PriorMode m : {PriorMode::kNone, PriorMode::kFull}) {
    std::size_t gt = 0, s0 = 0, s1 = 0, s2 = 0, tp = 0, tp2 = 0, fp = 0;
    double iou = 0, cen = 0, siz = 0;
    for (const auto& r : short_) {
      if (!r.ok || r.priors != m) continue;
      gt += r.gt;
      s0 += r.seen0;
      s1 += r.seen1;
      s2 += r.seen2;
      tp += r.e.eval.tp;
      tp2 += r.tp_seen2;
      fp += r.e.eval.fp;
      for (const auto& mt : r.e.eval.matches) {
        iou += mt.iou3d;
        cen += mt.centroid_dist_m;
        siz += mt.size_err_m;
      }
    }
    const auto pct = [](std::size_t a, std::size_t b) { return b ? fmt(100.0 * static_cast<double>(a) / static_cast<double>(b)) + " %" : std::string("-"); };
    const double k = tp ? static_cast<double>(tp) : 1.0;
    md += std::string("| ") + (m == PriorMode::kFull ? "full (ours)" : "none") + " | " + std::to_string(gt) + " | " +
          std::to_string(s0) + " / " + std::to_string(s1) + " / " + std::to_string(s2) + " | " + std::to_string(tp) +
          " (" + pct(tp, gt) + ") | " + std::to_string(tp2) + " (" + pct(tp2, s2) + ") | " + std::to_string(fp) +
          " | " + fmt(iou / k) + " | " + fmt(cen / k) + " | " + fmt(siz / k) + " |\n";
  }
  md += "\nCSV: `table3_short.csv` (every seed); runs `runs/short/`.\n\n";
  return md;
}

bool Bench::run() {
  std::error_code ec;
  fs::create_directories(out_, ec);
  if (ec || !fs::is_directory(out_, ec)) {
    diag_.error(out_, 0, "cannot create the output folder");
    return false;
  }
  scale_ = opt_.frames_scale > 0 ? opt_.frames_scale : (opt_.quick ? 0.2 : 1.0);
  seeds_ = opt_.seeds > 0 ? opt_.seeds : (opt_.quick ? 3 : 20);
  long_frames_ = opt_.long_frames > 0 ? opt_.long_frames : (opt_.quick ? 600 : 2400);
  sparse_frames_ = scaled(default_frames(opt_.sparse_scene), 20);

  if (!opt_.only_real) {
    log("Tables I, II, IV (scale %.3g)", scale_);
    tum_tables();
    log("synthetic scenes with the fr2_desk drift model");
    synthetic_drift();
    log("Table III (%d seeds, %d frames)", seeds_, sparse_frames_);
    sparse_table();
    log("short-arc sparse scenes (%d seeds, 12 frames)", seeds_);
    short_arcs();
    log("long latency run (%d frames)", long_frames_);
    long_run();
    log("priors evaluation");
    priors_eval();
  }
  log("real data");
  real_data();

  // Runtime CSVs (ours runs + long + real).
  {
    CsvTable st{{"run", "frames", "stage", "mean_ms", "p50_ms", "p99_ms", "max_ms", "run_dir"}, {}};
    CsvTable la{{"run", "frames", "core_mean_ms", "core_p50_ms", "core_p99_ms", "core_max_ms", "first10_p99_ms",
                 "last10_p99_ms", "last_over_first", "fps", "run_dir"},
                {}};
    std::vector<std::pair<std::string, const Experiment*>> timed;
    for (const auto& sr : scenes_) {
      const std::size_t kf = static_cast<std::size_t>(PriorMode::kFull);
      if (sr.ok[kf]) timed.emplace_back(sr.scene, &sr.runs[kf]);
    }
    if (long_ok_) timed.emplace_back(opt_.long_scene + "-long", &long_);
    for (const auto& rr : real_)
      if (rr.ok) timed.emplace_back(rr.sequence + "-" + rr.odometry, &rr.e);
    for (const auto& [name, e] : timed) {
      for (const auto& s : stage_stats(e->result))
        st.rows.push_back({name, num(e->result.frames), s.stage, num(s.mean), num(s.p50), num(s.p99), num(s.max),
                           rel(*e)});
      const LatencyStats ls = latency_stats(e->result);
      la.rows.push_back({name, num(e->result.frames), num(ls.mean_ms), num(ls.p50_ms), num(ls.p99_ms),
                         num(ls.max_ms), num(ls.first10_p99_ms), num(ls.last10_p99_ms),
                         num(ls.first10_p99_ms > 0 ? ls.last10_p99_ms / ls.first10_p99_ms : kNaN), num(ls.fps),
                         rel(*e)});
    }
    write("runtime.csv", st.text());
    write("latency.csv", la.text());
  }
  log("plots");
  plots();
  res_->report = report();
  write("report.md", res_->report);
  res_->failed = failures_.size();
  res_->wall_s = seconds_since(t0_);
  res_->ok = failures_.empty();
  log("done in %.1f s: %s/report.md", res_->wall_s, out_.c_str());
  return res_->ok;
}

}  // namespace

bool run_paper_bench(const PaperBenchOptions& opt, Diagnostics& diag, PaperBenchResult* result) {
  PaperBenchResult local;
  PaperBenchResult* res = result ? result : &local;
  *res = PaperBenchResult{};
  Bench b(opt, diag, res);
  return b.run();
}

}  // namespace objslam::sim
