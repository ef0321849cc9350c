// Absolute trajectory error with the semantics of TUM's evaluate_ate.py:
// associate.py's greedy timestamp matching, then Horn's closed-form rigid
// alignment (the SVD form of Umeyama without scale) of est onto gt, then the
// RMSE of the translational residuals.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "objslam/io/ate.hpp"

namespace objslam::io {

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
  std::vector<std::int64_t> tg(gt.size()), te(est.size());
  for (std::size_t i = 0; i < gt.size(); ++i) tg[i] = gt[i].t_ns;
  for (std::size_t j = 0; j < est.size(); ++j) te[j] = est[j].t_ns;
  const auto pairs = associate(tg, te, static_cast<std::int64_t>(std::llround(max_dt * 1e9)));
  s.pairs = pairs.size();
  if (pairs.size() < 3) return s;
  std::vector<Vec3> src, dst;
  src.reserve(pairs.size());
  dst.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    dst.push_back(gt[i].pose.t);
    src.push_back(est[j].pose.t);
  }
  if (!horn_align(src, dst, &s.alignment)) return s;
  std::vector<double> err(pairs.size());
  double sq = 0, sum = 0, sq0 = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    err[k] = (dst[k] - s.alignment * src[k]).norm();
    sq += err[k] * err[k];
    sum += err[k];
    sq0 += (dst[k] - src[k]).squaredNorm();
  }
  const double n = static_cast<double>(err.size());
  s.rmse = std::sqrt(sq / n);
  s.rmse_unaligned = std::sqrt(sq0 / n);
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

}  // namespace objslam::io
