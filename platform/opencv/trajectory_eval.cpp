#include "objslam/platform/trajectory_eval.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace objslam::platform {
namespace {

void set_error(std::string* e, const std::string& path, long line, const std::string& msg) {
  if (!e) return;
  *e = path;
  if (line > 0) *e += ":" + std::to_string(line);
  *e += ": " + msg;
}

bool skip_line(const std::string& s) {
  for (char c : s) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

}  // namespace

bool read_tum_trajectory(const std::string& path, std::vector<StampedPose>& out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    set_error(error, path, 0, "cannot open");
    return false;
  }
  out.clear();
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (skip_line(line)) continue;
    std::istringstream ss(line);
    double v[8];
    for (double& x : v)
      if (!(ss >> x)) {
        set_error(error, path, n, "expected 8 numbers: t tx ty tz qx qy qz qw");
        return false;
      }
    for (double x : v)
      if (!std::isfinite(x)) {
        set_error(error, path, n, "non-finite value");
        return false;
      }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-6) {
      set_error(error, path, n, "zero quaternion");
      return false;
    }
    StampedPose p;
    p.t = v[0];
    p.T_w_c.R = q.normalized().toRotationMatrix();
    p.T_w_c.t = Vec3(v[1], v[2], v[3]);
    out.push_back(p);
  }
  return true;
}

bool write_tum_trajectory(const std::string& path, const std::vector<StampedPose>& poses, bool atomic,
                          std::string* error) {
  const std::string tmp = atomic ? path + ".tmp" : path;
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) {
    set_error(error, tmp, 0, std::string("cannot write: ") + std::strerror(errno));
    return false;
  }
  std::fprintf(f, "# timestamp tx ty tz qx qy qz qw\n");
  for (const auto& p : poses) {
    Eigen::Quaterniond q(p.T_w_c.R);
    q.normalize();
    std::fprintf(f, "%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", p.t, p.T_w_c.t.x(), p.T_w_c.t.y(), p.T_w_c.t.z(),
                 q.x(), q.y(), q.z(), q.w());
  }
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  if (!ok) {
    set_error(error, tmp, 0, "write failed");
    return false;
  }
  if (atomic && std::rename(tmp.c_str(), path.c_str()) != 0) {
    set_error(error, path, 0, std::string("rename failed: ") + std::strerror(errno));
    return false;
  }
  return true;
}

bool read_tum_associations(const std::string& path, std::vector<AssociatedFrame>& out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    set_error(error, path, 0, "cannot open");
    return false;
  }
  out.clear();
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (skip_line(line)) continue;
    std::istringstream ss(line);
    AssociatedFrame a;
    if (!(ss >> a.t_rgb >> a.rgb >> a.t_depth >> a.depth)) {
      set_error(error, path, n, "expected: t_rgb rgb_path t_depth depth_path");
      return false;
    }
    out.push_back(a);
  }
  return true;
}

bool align_rigid(const std::vector<Vec3>& gt, const std::vector<Vec3>& est, Pose& T_gt_est) {
  const std::size_t n = gt.size();
  if (n < 3 || est.size() != n) return false;
  Vec3 mg = Vec3::Zero(), me = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mg += gt[i];
    me += est[i];
  }
  mg /= static_cast<double>(n);
  me /= static_cast<double>(n);
  Mat3 W = Mat3::Zero();  // sum (gt - mg)(est - me)^T
  for (std::size_t i = 0; i < n; ++i) W += (gt[i] - mg) * (est[i] - me).transpose();
  Eigen::JacobiSVD<Mat3> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-12 * std::max(1.0, svd.singularValues()(0))) return false;
  Mat3 S = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S(2, 2) = -1;
  T_gt_est.R = svd.matrixU() * S * svd.matrixV().transpose();
  T_gt_est.t = mg - T_gt_est.R * me;
  return T_gt_est.allFinite();
}

bool compute_ate(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est, AteResult& out,
                 double max_dt) {
  // TUM associate(): candidate pairs sorted by |dt|, greedily taken one-to-one.
  struct Cand {
    double dt;
    std::size_t g, e;
  };
  std::vector<Cand> cands;
  for (std::size_t e = 0; e < est.size(); ++e)
    for (std::size_t g = 0; g < gt.size(); ++g) {
      const double dt = std::abs(est[e].t - gt[g].t);
      if (dt < max_dt) cands.push_back({dt, g, e});
    }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
    if (a.dt != b.dt) return a.dt < b.dt;
    return a.e != b.e ? a.e < b.e : a.g < b.g;
  });
  std::vector<char> used_g(gt.size(), 0), used_e(est.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const auto& c : cands) {
    if (used_g[c.g] || used_e[c.e]) continue;
    used_g[c.g] = used_e[c.e] = 1;
    pairs.emplace_back(c.e, c.g);
  }
  std::sort(pairs.begin(), pairs.end());
  if (pairs.size() < 3) return false;
  std::vector<Vec3> pg, pe;
  for (const auto& [e, g] : pairs) {
    pe.push_back(est[e].T_w_c.t);
    pg.push_back(gt[g].T_w_c.t);
  }
  Pose T;
  if (!align_rigid(pg, pe, T)) return false;
  std::vector<double> err;
  double sq = 0, sum = 0;
  for (std::size_t i = 0; i < pg.size(); ++i) {
    const double d = (T * pe[i] - pg[i]).norm();
    err.push_back(d);
    sq += d * d;
    sum += d;
  }
  std::vector<double> sorted = err;
  std::sort(sorted.begin(), sorted.end());
  out.pairs = pg.size();
  out.rmse = std::sqrt(sq / static_cast<double>(pg.size()));
  out.mean = sum / static_cast<double>(pg.size());
  out.median = sorted.size() % 2 ? sorted[sorted.size() / 2]
                                 : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
  out.max = sorted.back();
  out.T_gt_est = T;
  return true;
}

}  // namespace objslam::platform
