// Priors evaluation against labelled boxes (paper §IV-C). See llm_eval.hpp.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "objslam/sim/llm_eval.hpp"

namespace objslam::sim {

int gt_orientation_class(const ObjectRow& o) {
  const Mat3 R = o.q.normalized().toRotationMatrix();
  int up = 0;
  for (int j = 1; j < 3; ++j)
    if (std::fabs(R(2, j)) > std::fabs(R(2, up))) up = j;
  const double kPi = 3.14159265358979323846;
  if (std::fabs(R(2, up)) < std::cos(kTiltDeg * kPi / 180.0)) return 2;  // tilted
  const double h = o.d[up];
  double m = 0;
  for (int j = 0; j < 3; ++j)
    if (j != up) m = std::max(m, o.d[j]);
  if (h >= kExtentRatio * m) return 0;
  if (m >= kExtentRatio * h) return 1;
  return 2;
}

bool evaluate_priors(const PriorsTable& priors, const std::vector<ObjectRow>& gt, const std::string& gt_file,
                     PriorsEval& out, Diagnostics& diag) {
  out = PriorsEval{};
  double sum_re = 0, sum_strict = 0, sum_weighted = 0;
  std::size_t exceed = 0;
  std::map<std::string, double> cat_sum;
  for (const ObjectRow& o : gt) {
    const ClassPrior* p = priors.find(o.label.c_str());
    if (!p) {
      diag.warning(gt_file, o.line, "no prior for label '" + o.label + "'; object skipped");
      ++out.unmatched;
      continue;
    }
    double pd[3] = {p->length, p->width, p->height};
    double gd[3] = {o.d.x(), o.d.y(), o.d.z()};
    std::sort(pd, pd + 3);
    std::sort(gd, gd + 3);
    double re = 0;
    for (int k = 0; k < 3; ++k) re += std::fabs(pd[k] - gd[k]) / gd[k];
    re /= 3.0;
    sum_re += re;
    cat_sum[o.label] += re;
    ++out.per_category[o.label].n;
    if (gd[0] * gd[1] * gd[2] > pd[0] * pd[1] * pd[2]) ++exceed;
    const int g = gt_orientation_class(o);
    const int q = p->orientation;
    if (g == q) {
      sum_strict += 1;
      sum_weighted += 1;
    } else if (g == 2 || q == 2) {
      sum_weighted += 0.5;
    }
    ++out.objects;
  }
  if (out.objects == 0) {
    diag.error(gt_file, 0, "no object has a prior: nothing to evaluate");
    return false;
  }
  const double n = static_cast<double>(out.objects);
  out.mre = sum_re / n;
  out.volume_exceed_share = static_cast<double>(exceed) / n;
  out.orientation_strict = sum_strict / n;
  out.orientation_weighted = sum_weighted / n;
  for (auto& [label, c] : out.per_category) c.mre = cat_sum[label] / static_cast<double>(c.n);
  return true;
}

std::string priors_eval_json(const PriorsEval& e) {
  nlohmann::ordered_json j;
  j["objects"] = e.objects;
  j["unmatched"] = e.unmatched;
  j["mre"] = e.mre;
  j["volume_exceed_share"] = e.volume_exceed_share;
  j["orientation_accuracy_strict"] = e.orientation_strict;
  j["orientation_accuracy_weighted"] = e.orientation_weighted;
  j["extent_ratio"] = kExtentRatio;
  j["tilt_deg"] = kTiltDeg;
  nlohmann::ordered_json cats = nlohmann::ordered_json::object();
  for (const auto& [label, c] : e.per_category) cats[label] = {{"n", c.n}, {"mre", c.mre}};
  j["mre_per_category"] = cats;
  return j.dump(2) + "\n";
}

}  // namespace objslam::sim
