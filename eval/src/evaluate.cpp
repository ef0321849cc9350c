// evaluate(): reads a run and a dataset, computes ATE, object matches and the
// IoU-over-time curves; eval_json()/curves_csv() format the result.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/stat.h>

#include "objslam/eval/eval.hpp"

namespace objslam::eval {
namespace {

bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string join(const std::string& dir, const char* name) {
  if (dir.empty()) return name;
  return dir.back() == '/' ? dir + name : dir + "/" + name;
}

/// summary.json's "frame" (the runner's key) or "trajectory_frame"; "" when
/// absent or unreadable.
std::string summary_frame(const std::string& path, Diagnostics& diag) {
  std::ifstream in(path);
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  const auto j = nlohmann::json::parse(ss.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    diag.warning(path, 0, "not a JSON object; ignored");
    return "";
  }
  for (const char* key : {"frame", "trajectory_frame"}) {
    auto it = j.find(key);
    if (it == j.end()) continue;
    if (!it->is_string()) {
      diag.warning(path, 0, std::string("'") + key + "' is not a string; ignored");
      return "";
    }
    return it->get<std::string>();
  }
  return "";
}

bool frame_is_gt(const std::string& f) {
  const std::string n = normalize_label(f);
  return n == "gt" || n == "groundtruth" || n == "ground truth";
}

void build_curves(const std::vector<EstObject>& history, const std::vector<GtObject>& gt, const EvalOptions& opt,
                  const Pose* align, EvalResult* r) {
  // The TPs with the most observations (ties: smaller id first).
  std::vector<const ObjectMatch*> top;
  for (const auto& m : r->matches) top.push_back(&m);
  std::stable_sort(top.begin(), top.end(), [](const ObjectMatch* a, const ObjectMatch* b) {
    return a->observations != b->observations ? a->observations > b->observations : a->est_id < b->est_id;
  });
  std::map<long, const GtObject*> gt_by_inst;
  for (const auto& g : gt) gt_by_inst[g.instance] = &g;
  // Curves for the ones asked for and for the trend below, whichever is more.
  const std::size_t need = opt.curve_objects > 0
                               ? static_cast<std::size_t>(std::max(opt.curve_objects, IouTrend::kTrendObjects))
                               : top.size();
  for (const ObjectMatch* m : top) {
    if (r->curves.size() == need) break;
    IouCurve c;
    c.est_id = m->est_id;
    c.gt_instance = m->gt_instance;
    c.label = m->est_label;
    c.observations = m->observations;
    const GtObject* g = gt_by_inst.at(m->gt_instance);
    std::vector<const EstObject*> rows;
    for (const auto& h : history)
      if (h.id == m->est_id) rows.push_back(&h);
    std::stable_sort(rows.begin(), rows.end(), [](const EstObject* a, const EstObject* b) { return a->t < b->t; });
    if (rows.empty()) continue;
    const double t0 = rows.front()->t;
    for (const EstObject* h : rows) {
      const EstObject e = align ? transformed(*h, *align) : *h;
      c.dt_s.push_back(h->t - t0);
      c.iou_err.push_back(1.0 - object_iou(e, *g));
    }
    r->curves.push_back(std::move(c));
  }
  // The trend over the most observed ones (curves are in that order), then
  // only the curves asked for.
  double first_sum = 0, last_sum = 0;
  int first_n = 0, objects = 0;
  for (const IouCurve& c : r->curves) {
    if (objects == IouTrend::kTrendObjects) break;
    ++objects;
    last_sum += c.iou_err.back();
    for (std::size_t k = 0; k < c.dt_s.size() && c.dt_s[k] < 1.0; ++k) first_sum += c.iou_err[k], ++first_n;
  }
  if (objects > 0 && first_n > 0) {
    r->iou_trend.valid = true;
    r->iou_trend.objects = objects;
    r->iou_trend.first_second = first_sum / first_n;
    r->iou_trend.last = last_sum / objects;
  }
  if (opt.curve_objects > 0 && r->curves.size() > static_cast<std::size_t>(opt.curve_objects))
    r->curves.resize(static_cast<std::size_t>(opt.curve_objects));
}

}  // namespace

EvalResult evaluate(const std::string& run_dir, const std::string& dataset_dir, const EvalOptions& opt,
                    Diagnostics& diag) {
  EvalResult r;
  const std::size_t errors_before = diag.errors();

  // Trajectory: optional on either side (then no ATE, and no map alignment).
  const std::string traj_path = join(run_dir, "trajectory.txt"), gt_path = join(dataset_dir, "groundtruth.txt");
  std::vector<TimedPose> est_traj, gt_traj;
  const bool have_est = file_exists(traj_path), have_gt = file_exists(gt_path);
  if (!have_est) diag.warning(traj_path, 0, "absent: no ATE");
  if (!have_gt) diag.warning(gt_path, 0, "absent: no ATE");
  if (have_est && have_gt && read_tum_trajectory(traj_path, est_traj, diag) &&
      read_tum_trajectory(gt_path, gt_traj, diag)) {
    r.ate = ate(est_traj, gt_traj, opt.max_dt);
    if (!r.ate.valid)
      diag.warning(traj_path, 0,
                   "only " + std::to_string(r.ate.pairs) + " poses associate with " + gt_path + ": no ATE");
  }

  // Map alignment decision (docs/EVAL.md).
  bool align = false;
  if (opt.align_map == AlignMap::kYes) {
    align = true;
  } else if (opt.align_map == AlignMap::kAuto) {
    const std::string frame = summary_frame(join(run_dir, "summary.json"), diag);
    align = !frame_is_gt(frame) && r.ate.valid && r.ate.rmse_unaligned > r.ate.rmse + opt.align_threshold_m;
  }
  if (align && !r.ate.valid) {
    diag.warning(join(run_dir, "map.csv"), 0, "map alignment requested but there is no ATE alignment; map used as is");
    align = false;
  }
  r.map_aligned = align;

  std::vector<EstObject> est;
  std::vector<GtObject> gt;
  read_map_csv(join(run_dir, "map.csv"), est, diag);
  // Ground-truth objects are optional like the trajectory: a real sequence
  // (a TUM bag's run writes only groundtruth.txt) is evaluated on its ATE.
  const std::string objects_path = join(dataset_dir, "objects.csv");
  r.objects_evaluated = file_exists(objects_path);
  if (!r.objects_evaluated) {
    diag.warning(objects_path, 0, "absent: no object metrics");
    r.ok = diag.errors() == errors_before;
    return r;
  }
  read_gt_objects(objects_path, gt, diag);
  if (align)
    for (auto& e : est) e = transformed(e, r.ate.alignment);
  evaluate_objects(est, gt, opt, &r);

  const std::string hist_path = join(run_dir, "map_history.csv");
  if (file_exists(hist_path)) {
    std::vector<EstObject> hist;
    if (read_map_history_csv(hist_path, hist, diag)) build_curves(hist, gt, opt, align ? &r.ate.alignment : nullptr, &r);
  }
  r.ok = diag.errors() == errors_before;
  return r;
}

std::string eval_json(const EvalResult& r) {
  using json = nlohmann::ordered_json;
  auto num_or_null = [](bool valid, double v) { return valid ? json(v) : json(nullptr); };
  json j;
  j["tp"] = r.tp;
  j["fp"] = r.fp;
  j["fn"] = r.fn;
  j["precision"] = r.precision;
  j["recall"] = r.recall;
  j["iou3d_mean"] = num_or_null(r.tp > 0, r.iou3d_mean);
  j["centroid_err_mean_m"] = num_or_null(r.tp > 0, r.centroid_err_mean_m);
  j["size_err_mean_m"] = num_or_null(r.tp > 0, r.size_err_mean_m);
  j["ate_rmse_m"] = num_or_null(r.ate.valid, r.ate.rmse);
  j["ate_mean_m"] = num_or_null(r.ate.valid, r.ate.mean);
  j["ate_median_m"] = num_or_null(r.ate.valid, r.ate.median);
  j["ate_max_m"] = num_or_null(r.ate.valid, r.ate.max);
  j["ate_unaligned_rmse_m"] = num_or_null(r.ate.valid, r.ate.rmse_unaligned);
  j["ate_pairs"] = r.ate.pairs;
  j["map_aligned"] = r.map_aligned;
  if (r.ate.valid) {
    const Eigen::Quaterniond q(r.ate.alignment.R);
    j["alignment"] = {{"t", {r.ate.alignment.t.x(), r.ate.alignment.t.y(), r.ate.alignment.t.z()}},
                      {"q_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
  }
  j["inputs_ok"] = r.ok;
  json objs = json::array();
  for (const auto& m : r.matches) {
    json o = {{"id", m.est_id},          {"label", m.est_label},       {"observations", m.observations},
              {"gt_instance", m.gt_instance}, {"gt_label", m.gt_label}, {"iou3d", m.iou3d},
              {"centroid_err_m", m.centroid_dist_m}, {"size_err_m", m.size_err_m}};
    if (m.est_instance >= 0) o["est_instance"] = m.est_instance;
    objs.push_back(o);
  }
  j["objects"] = objs;
  j["fp_ids"] = r.fp_ids;
  j["fn_instances"] = r.fn_instances;
  json curves = json::array();
  for (const auto& c : r.curves)
    curves.push_back({{"id", c.est_id}, {"gt_instance", c.gt_instance}, {"label", c.label},
                      {"observations", c.observations}, {"dt_s", c.dt_s}, {"iou_err", c.iou_err}});
  j["curves"] = curves;
  if (r.iou_trend.valid)
    j["iou_error_trend"] = {{"objects", r.iou_trend.objects},
                            {"first_second", r.iou_trend.first_second},
                            {"last", r.iou_trend.last},
                            {"ratio", r.iou_trend.ratio()}};
  else
    j["iou_error_trend"] = nullptr;
  return j.dump(2) + "\n";
}

std::string curves_csv(const EvalResult& r) {
  std::string s = "id,gt_instance,label,dt_s,iou,iou_err\n";
  char buf[128];
  for (const auto& c : r.curves) {
    std::string label = c.label;
    if (label.find_first_of(",\"") != std::string::npos) {
      std::string q = "\"";
      for (char ch : label) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      label = q + "\"";
    }
    for (std::size_t k = 0; k < c.dt_s.size(); ++k) {
      std::snprintf(buf, sizeof buf, ",%.6f,%.6f,%.6f\n", c.dt_s[k], 1.0 - c.iou_err[k], c.iou_err[k]);
      s += std::to_string(c.est_id) + "," + std::to_string(c.gt_instance) + "," + label + buf;
    }
  }
  return s;
}

}  // namespace objslam::eval
