// One-to-one matching of estimated objects to ground truth, and the per-pair
// metrics (3-D IoU, centroid error, size error).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "objslam/core/frontend/hungarian.hpp"
#include "objslam/core/geometry/iou3d.hpp"
#include "objslam/eval/eval.hpp"

namespace objslam::eval {
namespace {

// Synonym groups for --label-compat similar (normalised spellings). A label
// belongs to at most one group. Kept short and explicit (docs/EVAL.md): the
// usual COCO-detector names against the names scene annotations use.
const std::vector<std::vector<const char*>>& synonym_groups() {
  static const std::vector<std::vector<const char*>> g = {
      {"cabinet", "suitcase", "cupboard", "dresser", "wardrobe", "drawer", "chest of drawers"},
      {"table", "dining table", "desk", "coffee table", "side table"},
      {"tv", "tvmonitor", "tv monitor", "monitor", "screen", "television", "display"},
      {"couch", "sofa"},
      {"chair", "armchair", "stool", "office chair"},
      {"cup", "mug", "wine glass", "glass"},
      {"potted plant", "pottedplant", "plant", "flower pot", "vase"},
      {"cell phone", "phone", "mobile phone", "cellphone", "smartphone"},
      {"bookshelf", "bookcase", "shelf", "book shelf"},
      {"book", "notebook", "books"},
      {"laptop", "notebook computer", "computer"},
      {"keyboard", "computer keyboard"},
      {"mouse", "computer mouse"},
      {"bed", "mattress"},
      {"refrigerator", "fridge"},
      {"teddy bear", "teddy", "stuffed animal", "toy"},
      {"bin", "trash can", "garbage can", "waste bin", "dustbin"},
  };
  return g;
}

int synonym_group(const std::string& norm) {
  const auto& g = synonym_groups();
  for (std::size_t i = 0; i < g.size(); ++i)
    for (const char* s : g[i])
      if (norm == s) return static_cast<int>(i);
  return -1;
}

}  // namespace

std::string normalize_label(const std::string& s) {
  std::string o;
  bool space = false;
  for (char ch : s) {
    char c = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (c == '_' || c == '-' || c == '\t') c = ' ';
    if (c == ' ') {
      space = !o.empty();
      continue;
    }
    if (space) o += ' ';
    space = false;
    o += c;
  }
  return o;
}

bool labels_compatible(const std::string& a, const std::string& b, LabelCompat mode) {
  const std::string na = normalize_label(a), nb = normalize_label(b);
  if (na == nb) return true;
  if (mode == LabelCompat::kExact) return false;
  const int ga = synonym_group(na);
  return ga >= 0 && ga == synonym_group(nb);
}

std::vector<int> hungarian_assign(const std::vector<double>& cost, const std::vector<char>& allowed,
                                  std::size_t rows, std::size_t cols) {
  std::vector<int> out(rows, -1);
  if (rows == 0 || cols == 0) return out;
  // Forbidden pairs get a cost larger than any assignment's total of allowed
  // pairs could save, so the optimum first maximises the number of allowed
  // pairs, then minimises their total.
  double cmax = 0;
  bool any = false;
  for (std::size_t k = 0; k < rows * cols; ++k) {
    if (allowed[k] && std::isfinite(cost[k])) {
      cmax = std::max(cmax, std::fabs(cost[k]));
      any = true;
    }
  }
  if (!any) return out;
  const bool tr = rows > cols;  // the solver below needs n <= m
  const std::size_t n = tr ? cols : rows, m = tr ? rows : cols;
  const double big = 2.0 * cmax * static_cast<double>(n + 1) + 1.0;
  auto a = [&](std::size_t i, std::size_t j) {  // 1-based, in the (n x m) view
    const std::size_t r = tr ? j - 1 : i - 1, c = tr ? i - 1 : j - 1;
    const std::size_t k = r * cols + c;
    return (allowed[k] && std::isfinite(cost[k])) ? cost[k] : big;
  };
  // Kuhn-Munkres with potentials, the core's (objslam/core/frontend/hungarian.hpp), on storage of this size.
  std::vector<double> u(m + 1), v(m + 1), minv(m + 1);
  std::vector<std::int32_t> p(m + 1), way(m + 1);
  std::vector<std::uint8_t> used(m + 1);
  if (!objslam::lsap::solve_potentials(n, m, a, {u.data(), v.data(), minv.data(), p.data(), way.data(), used.data()}))
    return out;  // cannot happen: every cost is finite
  for (std::size_t j = 1; j <= m; ++j) {
    if (p[j] == 0) continue;
    const std::size_t pj = static_cast<std::size_t>(p[j]);
    const std::size_t r = tr ? j - 1 : pj - 1, c = tr ? pj - 1 : j - 1;
    if (allowed[r * cols + c] && std::isfinite(cost[r * cols + c])) out[r] = static_cast<int>(c);
  }
  return out;
}

double object_iou(const EstObject& e, const GtObject& g) {
  return iou3d(Pose{e.R, e.c}, e.a, Pose{g.R, g.c}, 0.5 * g.d);
}

double size_error(const EstObject& e, const GtObject& g) {
  Vec3 fe = 2.0 * e.a, fg = g.d;
  std::sort(fe.data(), fe.data() + 3);
  std::sort(fg.data(), fg.data() + 3);
  return (fe - fg).norm();
}

EstObject transformed(const EstObject& e, const Pose& T) {
  EstObject o = e;
  o.c = T * e.c;
  o.R = T.R * e.R;
  return o;
}

void evaluate_objects(const std::vector<EstObject>& est, const std::vector<GtObject>& gt, const EvalOptions& opt,
                      EvalResult* r) {
  const std::size_t n = est.size(), m = gt.size();
  std::vector<double> cost(n * m, 0.0);
  std::vector<char> allowed(n * m, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      const double d = (est[i].c - gt[j].c).norm();
      cost[i * m + j] = d;
      allowed[i * m + j] = d <= opt.gate_m && labels_compatible(est[i].label, gt[j].label, opt.label_compat);
    }
  }
  const std::vector<int> asg = hungarian_assign(cost, allowed, n, m);
  r->matches.clear();
  r->fp_ids.clear();
  r->fn_instances.clear();
  std::vector<char> gt_used(m, 0);
  double iou_sum = 0, cen_sum = 0, size_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (asg[i] < 0) {
      r->fp_ids.push_back(est[i].id);
      continue;
    }
    const GtObject& g = gt[static_cast<std::size_t>(asg[i])];
    gt_used[static_cast<std::size_t>(asg[i])] = 1;
    ObjectMatch mt;
    mt.est_id = est[i].id;
    mt.est_label = est[i].label;
    mt.est_instance = est[i].instance;
    mt.observations = est[i].observations;
    mt.gt_instance = g.instance;
    mt.gt_label = g.label;
    mt.centroid_dist_m = (est[i].c - g.c).norm();
    mt.iou3d = object_iou(est[i], g);
    mt.size_err_m = size_error(est[i], g);
    iou_sum += mt.iou3d;
    cen_sum += mt.centroid_dist_m;
    size_sum += mt.size_err_m;
    r->matches.push_back(mt);
  }
  for (std::size_t j = 0; j < m; ++j)
    if (!gt_used[j]) r->fn_instances.push_back(gt[j].instance);
  std::stable_sort(r->matches.begin(), r->matches.end(),
                   [](const ObjectMatch& a, const ObjectMatch& b) { return a.est_id < b.est_id; });
  std::sort(r->fp_ids.begin(), r->fp_ids.end());
  std::sort(r->fn_instances.begin(), r->fn_instances.end());
  r->tp = r->matches.size();
  r->fp = r->fp_ids.size();
  r->fn = r->fn_instances.size();
  r->precision = (r->tp + r->fp) ? static_cast<double>(r->tp) / static_cast<double>(r->tp + r->fp) : 0.0;
  r->recall = (r->tp + r->fn) ? static_cast<double>(r->tp) / static_cast<double>(r->tp + r->fn) : 0.0;
  const double k = static_cast<double>(r->tp);
  r->iou3d_mean = r->tp ? iou_sum / k : 0.0;
  r->centroid_err_mean_m = r->tp ? cen_sum / k : 0.0;
  r->size_err_mean_m = r->tp ? size_sum / k : 0.0;
}

}  // namespace objslam::eval
