// Shared building blocks of `objslam demo` and `objslam bench paper`.
#include "objslam/sim/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "objslam/sim/image_io.hpp"
#include "objslam/eval/plot.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/sim/synth.hpp"

namespace objslam::sim {

using namespace objslam::eval;  // the metrics and plots (eval/)

namespace {
std::string read_all(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return {};
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

bool generate_scene(const std::string& scene, std::uint64_t seed, int frames, const std::string& dir, bool images,
                    Diagnostics& diag, const std::vector<std::pair<std::string, std::string>>& settings) {
  synth::SceneSpec spec;
  if (!synth::named_scene(scene, &spec) && !synth::parse_scene_file(scene, &spec, diag)) {
    diag.error(scene, 0, "unknown scene (named scenes: office, fr1-like, fr2-like, fr3-like, 3rscan-like, tiny)");
    return false;
  }
  if (frames > 0) spec.frames = frames;
  for (const auto& [key, value] : settings) {
    std::string err;
    if (!synth::apply_setting(&spec, key, value, &err)) {
      diag.error(scene, 0, "setting " + key + "=" + value + ": " + err);
      return false;
    }
  }
  synth::Scene sc;
  if (!synth::build_scene(spec, seed, &sc, diag)) return false;
  const std::string text = synth::scene_text(sc);
  if (read_all(dir + "/scene.txt") == text && !read_all(dir + "/detections.csv").empty()) return true;  // cached
  synth::WriteOptions wo;
  wo.images = images;
  return synth::write_dataset(sc, dir, wo, diag);
}

bool run_experiment(const std::string& dataset, const std::string& run_dir, Experiment* e, Diagnostics& diag) {
  OpenCvImageLoader loader;
  e->run_dir = run_dir;
  e->run.checkpoint_frames = 0;
  e->ok = run_dataset(dataset, run_dir, e->run, &loader, nullptr, diag, &e->result);
  if (!e->ok) return false;
  EvalOptions eo;
  e->eval = evaluate(run_dir, dataset, eo, diag);
  write_file_atomic(run_dir + "/eval.json", eval_json(e->eval), diag);
  write_file_atomic(run_dir + "/iou_curves.csv", curves_csv(e->eval), diag);
  return e->eval.ok;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double idx = p / 100.0 * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(idx));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

LatencyStats latency_stats(const RunResult& r, bool all_stages) {
  LatencyStats s;
  std::vector<double> v, all;
  for (const auto& row : r.timing) {
    double core = 0, tot = 0;
    for (std::size_t k = 0; k < row.ms.size(); ++k) {
      tot += row.ms[k];
      if (all_stages || (k < r.stages.size() && (r.stages[k] == "association" || r.stages[k] == "optimisation")))
        core += row.ms[k];
    }
    v.push_back(core);
    all.push_back(tot);
  }
  if (v.empty()) return s;
  double sum = 0, sum_all = 0;
  for (double x : v) sum += x;
  for (double x : all) sum_all += x;
  s.mean_ms = sum / static_cast<double>(v.size());
  s.p50_ms = percentile(v, 50);
  s.p99_ms = percentile(v, 99);
  s.max_ms = *std::max_element(v.begin(), v.end());
  const std::size_t n10 = std::max<std::size_t>(1, v.size() / 10);
  s.first10_p99_ms = percentile(std::vector<double>(v.begin(), v.begin() + static_cast<long>(n10)), 99);
  s.last10_p99_ms = percentile(std::vector<double>(v.end() - static_cast<long>(n10), v.end()), 99);
  const double mean_all = sum_all / static_cast<double>(all.size());
  s.fps = mean_all > 0 ? 1000.0 / mean_all : 0;
  return s;
}

bool plot_run_top_down(const std::string& png, const std::string& title, const std::string& dataset,
                       const std::string& run_dir, const std::vector<TrajectoryRow>& trajectory,
                       const Pose* alignment, Diagnostics& diag, const TopDownStyle& style) {
  std::vector<GtObject> gt;
  std::vector<EstObject> est;
  Diagnostics quiet;  // a dataset without objects.csv / groundtruth.txt is drawn without them
  read_gt_objects(dataset + "/objects.csv", gt, quiet);
  read_map_csv(run_dir + "/map.csv", est, diag);
  if (alignment) {
    for (auto& o : est) o = transformed(o, *alignment);
  }
  TopDownMap m = make_top_down(gt, est, style.label_ids);
  m.title = title;
  m.width = style.width;
  m.height = style.height;
  m.label_scale = style.label_scale;
  std::vector<TimedPose> gtt;
  if (read_tum_trajectory(dataset + "/groundtruth.txt", gtt, quiet)) {
    PlotPolyline g;
    g.name = "ground-truth trajectory";
    for (const auto& p : gtt) g.xyz.push_back(p.pose.t);
    m.trajectories.push_back(g);
  }
  PlotPolyline traj;
  traj.name = "estimated trajectory";
  for (const auto& row : trajectory) traj.xyz.push_back(alignment ? *alignment * row.T_w_c.t : row.T_w_c.t);
  m.trajectories.push_back(traj);
  if (style.view_around_trajectory_m > 0) {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& t : m.trajectories)
      for (const auto& p : t.xyz) {
        if (!p.allFinite()) continue;
        x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
      }
    if (x1 >= x0) {
      m.fixed_view = true;
      m.view_x0 = x0 - style.view_around_trajectory_m, m.view_x1 = x1 + style.view_around_trajectory_m;
      m.view_y0 = y0 - style.view_around_trajectory_m, m.view_y1 = y1 + style.view_around_trajectory_m;
    }
  }
  if (m.fixed_view) {
    std::size_t outside = 0;
    for (const auto& e : m.ellipsoids) {
      const Vec3& c = e.T.t;
      outside += !(c.x() >= m.view_x0 && c.x() <= m.view_x1 && c.y() >= m.view_y0 && c.y() <= m.view_y1);
    }
    if (outside > 0)
      m.title += " (" + std::to_string(outside) + " centred > " + fmt(style.view_around_trajectory_m, 1) +
                 " m outside the camera path's extent not drawn)";
  }
  return write_top_down_png(png, m, diag);
}

bool plot_top_down(const std::string& png, const std::string& dataset, const Experiment& e, Diagnostics& diag) {
  return plot_run_top_down(png, e.name + " - " + dataset, dataset, e.run_dir, e.result.trajectory,
                           e.eval.map_aligned ? &e.eval.ate.alignment : nullptr, diag);
}

bool plot_latency(const std::string& png, const std::vector<const Experiment*>& runs, Diagnostics& diag) {
  LinePlot p;
  p.title = "per-frame latency (association + optimisation)";
  p.x_label = "frame";
  p.y_label = "ms";
  p.y_include_zero = true;
  for (const Experiment* e : runs) {
    Series s;
    s.name = e->name;
    const auto& r = e->result;
    // Median over blocks of 10 frames keeps the plot readable on long runs.
    const std::size_t block = std::max<std::size_t>(1, r.timing.size() / 300);
    for (std::size_t i = 0; i < r.timing.size(); i += block) {
      std::vector<double> b;
      for (std::size_t k = i; k < std::min(r.timing.size(), i + block); ++k) {
        double v = 0;
        for (std::size_t j = 0; j < r.timing[k].ms.size(); ++j)
          if (r.stages[j] == "association" || r.stages[j] == "optimisation") v += r.timing[k].ms[j];
        b.push_back(v);
      }
      s.x.push_back(static_cast<double>(i));
      s.y.push_back(percentile(b, 50));
    }
    p.series.push_back(s);
  }
  return write_line_plot_png(png, p, diag);
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

}  // namespace objslam::sim
