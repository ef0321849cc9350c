// `objslam eval`: object and trajectory metrics of a run against a dataset's
// ground truth, optional JSON, IoU-over-time CSV and figures (docs/EVAL.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "command.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/eval/eval.hpp"
#include "objslam/eval/plot.hpp"
#include "objslam/io/atomic_file.hpp"

namespace {

using namespace objslam::sim;
using namespace objslam::eval;
namespace cli = objslam::cli;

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

/// What the command line asks of `objslam eval`.
struct EvalCommand {
  std::string run_dir, dataset_dir, json_path, curves_path, plot_map, plot_iou;
  EvalOptions opt;
  bool strict = false, quiet = false;
};

/// The options of the matching and alignment (numbers and modes).
void add_metric_options(cli::Parser& p, EvalOptions* opt) {
  p.value("--gate", cli::real(&opt->gate_m, [](double v) { return v > 0; }, "needs a positive number of metres"))
      .choice("--label-compat", &opt->label_compat, {{"exact", LabelCompat::kExact}, {"similar", LabelCompat::kSimilar}})
      .flag("--align-map", [opt] { opt->align_map = AlignMap::kYes; })
      .flag("--no-align-map", [opt] { opt->align_map = AlignMap::kNo; })
      .value("--align-threshold",
             cli::real(&opt->align_threshold_m, [](double v) { return v >= 0; }, "needs a non-negative number of metres"))
      .value("--max-dt", cli::real(&opt->max_dt, [](double v) { return v > 0; }, "needs a positive number of seconds"))
      .value("--curve-objects", cli::integer(&opt->curve_objects, 0, 1000000, "needs a non-negative integer"));
}

/// Parses the command line into *cmd; -1 to go on, else the exit code (--help: 0, bad usage: 2).
int parse_eval_command(int argc, char** argv, EvalCommand* cmd) {
  cli::Parser p("objslam eval");
  p.text("--run", &cmd->run_dir)
      .text("--dataset", &cmd->dataset_dir)
      .text("--json", &cmd->json_path)
      .text("--curves-csv", &cmd->curves_path)
      .text("--plot-map", &cmd->plot_map)
      .text("--plot-iou", &cmd->plot_iou)
      .flag("--strict", &cmd->strict)
      .flag("--quiet", &cmd->quiet);
  add_metric_options(p, &cmd->opt);
  const int parsed = p.parse_command(argc, argv, usage);
  if (parsed >= 0) return parsed;
  if (cmd->run_dir.empty() || cmd->dataset_dir.empty()) {
    std::fprintf(stderr, "objslam eval: --run and --dataset are required\n");
    usage();
    return 2;
  }
  return -1;
}

/// --plot-map: ground-truth boxes, estimated ellipses and both trajectories,
/// everything in the ground-truth frame (the run is moved by the ATE alignment
/// exactly when its map was).
void plot_map_figure(const EvalCommand& cmd, const EvalResult& r, Diagnostics& diag) {
  Diagnostics quiet_diag;  // the files were already checked by evaluate()
  std::vector<EstObject> est;
  std::vector<GtObject> gt;
  std::vector<TimedPose> traj, gt_traj;
  read_map_csv(cmd.run_dir + "/map.csv", est, quiet_diag);
  read_gt_objects(cmd.dataset_dir + "/objects.csv", gt, quiet_diag);
  read_tum_trajectory(cmd.run_dir + "/trajectory.txt", traj, quiet_diag);
  read_tum_trajectory(cmd.dataset_dir + "/groundtruth.txt", gt_traj, quiet_diag);
  if (r.map_aligned) {
    for (auto& e : est) e = transformed(e, r.ate.alignment);
    for (auto& p : traj) p.pose = r.ate.alignment * p.pose;
  }
  TopDownMap m = make_top_down(gt, est);
  m.title = cmd.run_dir;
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
  write_top_down_png(cmd.plot_map, m, diag);
}

/// The files asked for: --json, --curves-csv, --plot-map, --plot-iou.
void write_eval_files(const EvalCommand& cmd, const EvalResult& r, Diagnostics& diag) {
  if (!cmd.json_path.empty()) {
    const std::string j = eval_json(r);
    if (cmd.json_path == "-")
      std::fputs(j.c_str(), stdout);
    else
      write_file_atomic(cmd.json_path, j, diag);
  }
  if (!cmd.curves_path.empty()) {
    if (r.curves.empty()) diag.warning(cmd.run_dir + "/map_history.csv", 0, "absent or no matched object in it: no curves");
    write_file_atomic(cmd.curves_path, curves_csv(r), diag);
  }
  if (!cmd.plot_map.empty()) plot_map_figure(cmd, r, diag);
  if (!cmd.plot_iou.empty()) {
    if (r.curves.empty()) diag.warning(cmd.plot_iou, 0, "no IoU curves (map_history.csv absent?): empty figure");
    write_line_plot_png(cmd.plot_iou, iou_error_plot(r), diag);
  }
}

/// The metrics in three lines (to standard error when the JSON goes to standard output).
void print_eval_summary(const EvalCommand& cmd, const EvalResult& r) {
  std::FILE* o = cmd.json_path == "-" ? stderr : stdout;
  if (r.objects_evaluated)
    std::fprintf(o, "objects: TP %zu  FP %zu  FN %zu  precision %.3f  recall %.3f\n", r.tp, r.fp, r.fn, r.precision,
                 r.recall);
  else
    std::fprintf(o, "objects: not evaluated (no objects.csv)\n");
  if (r.tp > 0)
    std::fprintf(o, "over TPs: 3D IoU %.3f  centroid error %.3f m  size error %.3f m\n", r.iou3d_mean,
                 r.centroid_err_mean_m, r.size_err_mean_m);
  if (r.iou_trend.valid)
    std::fprintf(o, "1 - IoU of the %d most observed TPs: first second %.3f, last %.3f (%.2fx)\n", r.iou_trend.objects,
                 r.iou_trend.first_second, r.iou_trend.last, r.iou_trend.ratio());
  if (r.ate.valid)
    std::fprintf(o, "ATE RMSE %.4f m over %zu poses (mean %.4f, median %.4f, max %.4f)%s\n", r.ate.rmse, r.ate.pairs,
                 r.ate.mean, r.ate.median, r.ate.max, r.map_aligned ? "; map aligned" : "");
  else
    std::fprintf(o, "ATE: not computed\n");
}

int run(int argc, char** argv) {
  EvalCommand cmd;
  const int parsed = parse_eval_command(argc, argv, &cmd);
  if (parsed >= 0) return parsed;

  Diagnostics diag;
  const EvalResult r = evaluate(cmd.run_dir, cmd.dataset_dir, cmd.opt, diag);
  write_eval_files(cmd, r, diag);
  diag.print(stderr);
  if (!cmd.quiet) print_eval_summary(cmd, r);
  return diag.ok(cmd.strict) ? 0 : 1;
}

objslam::apps::CommandRegistrar reg("eval", "metrics of a run vs ground truth (objects, ATE, IoU over time)", &run);

}  // namespace
