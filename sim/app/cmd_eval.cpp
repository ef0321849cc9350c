// `objslam eval`: object and trajectory metrics of a run against a dataset's
// ground truth, optional JSON, IoU-over-time CSV and figures (docs/EVAL.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "objslam/sim/command.hpp"
#include "objslam/sim/eval.hpp"
#include "objslam/sim/plot.hpp"

namespace {

using namespace objslam::sim;

void usage() {
  std::printf(
      "usage: objslam eval --run OUT --dataset DIR [options]\n"
      "  --run OUT              run folder: map.csv, trajectory.txt, [summary.json, map_history.csv]\n"
      "  --dataset DIR          dataset folder: objects.csv, groundtruth.txt\n"
      "  --json FILE            write the metrics as JSON ('-': standard output)\n"
      "  --gate M               max centroid distance of a match in metres (default 1.0)\n"
      "  --label-compat MODE    exact (default) | similar (synonym groups, docs/EVAL.md)\n"
      "  --align-map            move the map by the ATE alignment before matching\n"
      "  --no-align-map         never (default: not when summary.json's \"frame\" is \"groundtruth\", else\n"
      "                         when aligning lowers the ATE by more than --align-threshold)\n"
      "  --align-threshold M    default 0.05 m\n"
      "  --max-dt S             timestamp association window in seconds (default 0.02)\n"
      "  --curves-csv FILE      1 - IoU over time of the matched objects (needs map_history.csv)\n"
      "  --curve-objects N      curves for the N most observed matches (default 5, 0: all)\n"
      "  --plot-map PNG         top-down figure: ground-truth boxes, estimated ellipses, trajectories\n"
      "  --plot-iou PNG         figure of the IoU-error curves\n"
      "  --strict               warnings fail too\n"
      "  --quiet                no summary on standard output\n");
}

bool parse_num(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return *s && !*end && std::isfinite(*v);
}

int run(int argc, char** argv) {
  std::string run_dir, dataset_dir, json_path, curves_path, plot_map, plot_iou;
  EvalOptions opt;
  bool strict = false, quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "eval: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    double v = 0;
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--run") {
      run_dir = next("--run");
    } else if (a == "--dataset") {
      dataset_dir = next("--dataset");
    } else if (a == "--json") {
      json_path = next("--json");
    } else if (a == "--gate") {
      if (!parse_num(next("--gate"), &v) || v <= 0) {
        std::fprintf(stderr, "eval: --gate needs a positive number of metres\n");
        return 2;
      }
      opt.gate_m = v;
    } else if (a == "--label-compat") {
      const std::string m = next("--label-compat");
      if (m == "exact") {
        opt.label_compat = LabelCompat::kExact;
      } else if (m == "similar") {
        opt.label_compat = LabelCompat::kSimilar;
      } else {
        std::fprintf(stderr, "eval: --label-compat exact | similar\n");
        return 2;
      }
    } else if (a == "--align-map") {
      opt.align_map = AlignMap::kYes;
    } else if (a == "--no-align-map") {
      opt.align_map = AlignMap::kNo;
    } else if (a == "--align-threshold") {
      if (!parse_num(next("--align-threshold"), &v) || v < 0) {
        std::fprintf(stderr, "eval: --align-threshold needs a non-negative number of metres\n");
        return 2;
      }
      opt.align_threshold_m = v;
    } else if (a == "--max-dt") {
      if (!parse_num(next("--max-dt"), &v) || v <= 0) {
        std::fprintf(stderr, "eval: --max-dt needs a positive number of seconds\n");
        return 2;
      }
      opt.max_dt = v;
    } else if (a == "--curves-csv") {
      curves_path = next("--curves-csv");
    } else if (a == "--curve-objects") {
      if (!parse_num(next("--curve-objects"), &v) || v < 0 || v != std::floor(v) || v > 1e6) {
        std::fprintf(stderr, "eval: --curve-objects needs a non-negative integer\n");
        return 2;
      }
      opt.curve_objects = static_cast<int>(v);
    } else if (a == "--plot-map") {
      plot_map = next("--plot-map");
    } else if (a == "--plot-iou") {
      plot_iou = next("--plot-iou");
    } else if (a == "--strict") {
      strict = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      std::fprintf(stderr, "eval: unknown option '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (run_dir.empty() || dataset_dir.empty()) {
    std::fprintf(stderr, "eval: --run and --dataset are required\n");
    usage();
    return 2;
  }

  Diagnostics diag;
  const EvalResult r = evaluate(run_dir, dataset_dir, opt, diag);

  if (!json_path.empty()) {
    const std::string j = eval_json(r);
    if (json_path == "-")
      std::fputs(j.c_str(), stdout);
    else
      write_text_file(json_path, j, diag);
  }
  if (!curves_path.empty()) {
    if (r.curves.empty()) diag.warning(run_dir + "/map_history.csv", 0, "absent or no matched object in it: no curves");
    write_text_file(curves_path, curves_csv(r), diag);
  }
  if (!plot_map.empty()) {
    // Everything in the ground-truth frame: the run is moved by the ATE
    // alignment exactly when its map was.
    Diagnostics quiet_diag;  // the files were already checked by evaluate()
    std::vector<EstObject> est;
    std::vector<GtObject> gt;
    std::vector<TimedPose> traj, gt_traj;
    read_map_csv(run_dir + "/map.csv", est, quiet_diag);
    read_gt_objects(dataset_dir + "/objects.csv", gt, quiet_diag);
    read_tum_trajectory(run_dir + "/trajectory.txt", traj, quiet_diag);
    read_tum_trajectory(dataset_dir + "/groundtruth.txt", gt_traj, quiet_diag);
    if (r.map_aligned) {
      for (auto& e : est) e = transformed(e, r.ate.alignment);
      for (auto& p : traj) p.pose = r.ate.alignment * p.pose;
    }
    TopDownMap m = make_top_down(gt, est);
    m.title = run_dir;
    PlotPolyline g, e;
    g.name = "ground-truth trajectory";
    g.has_color = true;
    g.color = Rgb{120, 120, 120};
    for (const auto& p : gt_traj) g.xyz.push_back(p.pose.t);
    e.name = "estimated trajectory";
    e.has_color = true;
    e.color = palette(0);
    for (const auto& p : traj) e.xyz.push_back(p.pose.t);
    if (!g.xyz.empty()) m.trajectories.push_back(g);
    if (!e.xyz.empty()) m.trajectories.push_back(e);
    std::string err;
    if (!write_top_down_png(plot_map, m, &err)) diag.error(plot_map, 0, err);
  }
  if (!plot_iou.empty()) {
    std::string err;
    if (r.curves.empty()) diag.warning(plot_iou, 0, "no IoU curves (map_history.csv absent?): empty figure");
    if (!write_line_plot_png(plot_iou, iou_error_plot(r), &err)) diag.error(plot_iou, 0, err);
  }

  diag.print(stderr);
  if (!quiet) {
    std::FILE* o = json_path == "-" ? stderr : stdout;
    std::fprintf(o, "objects: TP %zu  FP %zu  FN %zu  precision %.3f  recall %.3f\n", r.tp, r.fp, r.fn, r.precision,
                 r.recall);
    if (r.tp > 0)
      std::fprintf(o, "over TPs: 3D IoU %.3f  centroid error %.3f m  size error %.3f m\n", r.iou3d_mean,
                   r.centroid_err_mean_m, r.size_err_mean_m);
    if (r.ate.valid)
      std::fprintf(o, "ATE RMSE %.4f m over %zu poses (mean %.4f, median %.4f, max %.4f)%s\n", r.ate.rmse, r.ate.pairs,
                   r.ate.mean, r.ate.median, r.ate.max, r.map_aligned ? "; map aligned" : "");
    else
      std::fprintf(o, "ATE: not computed\n");
  }
  return diag.ok(strict) ? 0 : 1;
}

objslam::sim::CommandRegistrar reg("eval", "metrics of a run vs ground truth (objects, ATE, IoU over time)", &run);

}  // namespace
