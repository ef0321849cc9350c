// Absolute trajectory error with the semantics of TUM's evaluate_ate.py:
// associate.py's greedy timestamp matching, then Horn's closed-form rigid
// alignment (the SVD form of Umeyama without scale) of est onto gt, then the
// RMSE of the translational residuals.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "objslam/sim/eval.hpp"

namespace objslam::sim {

std::vector<std::pair<std::size_t, std::size_t>> associate_timestamps(const std::vector<TimedPose>& gt,
                                                                      const std::vector<TimedPose>& est,
                                                                      double max_dt, double offset) {
  // Candidates (|dt|, gt time, est time) as associate.py builds them, but
  // found through a sorted window instead of all n*m pairs.
  std::vector<std::tuple<double, std::size_t, std::size_t>> cand;
  for (std::size_t j = 0; j < est.size(); ++j) {
    const double te = est[j].t + offset;
    auto lo = std::lower_bound(gt.begin(), gt.end(), te - max_dt,
                               [](const TimedPose& p, double v) { return p.t < v; });
    for (auto it = lo; it != gt.end() && it->t <= te + max_dt; ++it) {
      const double d = std::fabs(it->t - te);
      if (d < max_dt) cand.emplace_back(d, static_cast<std::size_t>(it - gt.begin()), j);
    }
  }
  // Python sorts (diff, a, b) tuples; indices order like the (sorted) times.
  std::sort(cand.begin(), cand.end());
  std::vector<char> used_gt(gt.size(), 0), used_est(est.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [d, i, j] : cand) {
    (void)d;
    if (used_gt[i] || used_est[j]) continue;
    used_gt[i] = used_est[j] = 1;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool horn_align(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, Pose* T) {
  *T = Pose::Identity();
  const std::size_t n = src.size();
  if (n < 3 || dst.size() != n) return false;
  Vec3 ms = Vec3::Zero(), md = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ms += src[i];
    md += dst[i];
  }
  ms /= static_cast<double>(n);
  md /= static_cast<double>(n);
  // W = sum (dst_i - md)(src_i - ms)^T;  R = U S V^T maximises tr(R^T W).
  Mat3 W = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) W += (dst[i] - md) * (src[i] - ms).transpose();
  Eigen::JacobiSVD<Mat3> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 S = Mat3::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  T->R = svd.matrixU() * S * svd.matrixV().transpose();
  T->t = md - T->R * ms;
  return T->allFinite();
}

AteStats ate(const std::vector<TimedPose>& est, const std::vector<TimedPose>& gt, double max_dt) {
  AteStats s;
  const auto pairs = associate_timestamps(gt, est, max_dt);
  s.pairs = pairs.size();
  if (pairs.size() < 3) return s;
  std::vector<Vec3> src, dst;
  src.reserve(pairs.size());
  dst.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    dst.push_back(gt[i].T.t);
    src.push_back(est[j].T.t);
  }
  if (!horn_align(src, dst, &s.alignment)) return s;
  std::vector<double> err(pairs.size());
  double sq = 0, sum = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    err[k] = (dst[k] - s.alignment * src[k]).norm();
    sq += err[k] * err[k];
    sum += err[k];
  }
  const double n = static_cast<double>(err.size());
  s.rmse = std::sqrt(sq / n);
  s.mean = sum / n;
  s.max = *std::max_element(err.begin(), err.end());
  std::sort(err.begin(), err.end());
  const std::size_t h = err.size() / 2;
  s.median = err.size() % 2 ? err[h] : 0.5 * (err[h - 1] + err[h]);  // numpy.median
  s.valid = true;
  return s;
}

double ate_rmse(const std::vector<TimedPose>& est, const std::vector<TimedPose>& gt, Pose* alignment,
                double max_dt) {
  const AteStats s = ate(est, gt, max_dt);
  if (alignment) *alignment = s.alignment;
  return s.valid ? s.rmse : -1.0;
}

}  // namespace objslam::sim
