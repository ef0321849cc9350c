// Factors 3-5: size, orientation and centroid priors (paper Eq. (3)).
#include <Eigen/Geometry>  // cross()
#include <cmath>

#include "objslam/core/factors/centroid_prior.hpp"
#include "objslam/core/factors/orientation_prior.hpp"
#include "objslam/core/factors/size_prior.hpp"

namespace objslam {

namespace {

bool sigma_ok(const Vec3& s) { return s.allFinite() && s.minCoeff() > 0.0; }

Prior3Eval finish(const Vec3& r_raw, const Vec3& sigma, const Eigen::Matrix<double, 3, 9>& J_raw) {
  Prior3Eval o;
  for (int k = 0; k < 3; ++k) {
    o.r(k) = r_raw(k) / sigma(k);
    o.J_q.row(k) = J_raw.row(k) / sigma(k);
  }
  o.cost = 0.5 * o.r.squaredNorm();
  return o;
}

bool finite(const Prior3Eval& o) { return o.r.allFinite() && o.J_q.allFinite() && std::isfinite(o.cost); }

}  // namespace

// ----------------------------------------------------------------- size prior
std::array<int, 3> sort_permutation(const Vec3& v) {
  std::array<int, 3> p{0, 1, 2};
  // Insertion sort, stable: ties keep the index order (deterministic).
  for (int i = 1; i < 3; ++i) {
    for (int j = i; j > 0 && v(p[static_cast<std::size_t>(j)]) < v(p[static_cast<std::size_t>(j - 1)]); --j) {
      const int t = p[static_cast<std::size_t>(j)];
      p[static_cast<std::size_t>(j)] = p[static_cast<std::size_t>(j - 1)];
      p[static_cast<std::size_t>(j - 1)] = t;
    }
  }
  return p;
}

Vec3 sorted3(const Vec3& v) {
  const std::array<int, 3> p = sort_permutation(v);
  return Vec3(v(p[0]), v(p[1]), v(p[2]));
}

Vec3 prior_semi_axes(double length, double width, double height) {
  return 0.5 * sorted3(Vec3(length, width, height));
}

SizePriorTarget size_prior_target(const Vec3& s_alpha, const Vec3& s_o, double p, double k_s) {
  const double w = std::isfinite(p) ? std::fmin(1.0, std::fmax(0.0, p)) : 0.0;
  const Vec3 sa = sorted3(s_alpha), so = sorted3(s_o);
  SizePriorTarget t;
  t.s_hat = w * sa + (1.0 - w) * so;
  t.sigma = k_s * sa;
  t.s_alpha = sa;
  return t;
}

SizePriorTarget size_prior_target_up(const Vec3& s_alpha_hhu, const Vec3& s_o_hhu, double p, double k_s) {
  const double w = std::isfinite(p) ? std::fmin(1.0, std::fmax(0.0, p)) : 0.0;
  auto layout = [](const Vec3& v) {
    return v(0) <= v(1) ? Vec3(v(0), v(1), v(2)) : Vec3(v(1), v(0), v(2));
  };
  const Vec3 sa = layout(s_alpha_hhu), so = layout(s_o_hhu);
  SizePriorTarget t;
  t.s_hat = w * sa + (1.0 - w) * so;
  t.sigma = k_s * sa;
  t.s_alpha = sa;
  return t;
}

std::array<int, 3> size_prior_permutation(const Vec3& s, bool up_axis) {
  if (!up_axis) return sort_permutation(s);
  return s(0) <= s(1) ? std::array<int, 3>{0, 1, 2} : std::array<int, 3>{1, 0, 2};
}

Status eval_size_prior(const Quadric& q, const Vec3& s_hat_sorted, const Vec3& sigma, Prior3Eval* out,
                       bool up_axis) {
  if (!q.allFinite() || !s_hat_sorted.allFinite() || !sigma_ok(sigma) || !(q.s.minCoeff() > 0.0) ||
      !(s_hat_sorted.minCoeff() > 0.0))
    return Status::kInvalidInput;
  const std::array<int, 3> perm = size_prior_permutation(q.s, up_axis);
  // Log-normal form (see size_prior.hpp): a semi-axis is a scale quantity,
  // and the cost grows without bound as it collapses towards 0.
  Vec3 r, lambda;
  Eigen::Matrix<double, 3, 9> J = Eigen::Matrix<double, 3, 9>::Zero();
  for (int k = 0; k < 3; ++k) {
    const int i = perm[static_cast<std::size_t>(k)];
    lambda(k) = std::log1p(sigma(k) / s_hat_sorted(k));
    r(k) = std::log(q.s(i) / s_hat_sorted(k));
    J(k, 6 + i) = 1.0 / q.s(i);
  }
  const Prior3Eval o = finish(r, lambda, J);
  if (!finite(o)) return Status::kInvalidInput;
  if (out) *out = o;
  return Status::kOk;
}

// ------------------------------------------------------------- centroid prior
Status eval_centroid_prior(const Quadric& q, const Vec3& t_alpha, const Vec3& sigma, Prior3Eval* out) {
  if (!q.allFinite() || !t_alpha.allFinite() || !sigma_ok(sigma)) return Status::kInvalidInput;
  Eigen::Matrix<double, 3, 9> J = Eigen::Matrix<double, 3, 9>::Zero();
  J.block<3, 3>(0, 3).setIdentity();
  const Prior3Eval o = finish(q.t - t_alpha, sigma, J);
  if (!finite(o)) return Status::kInvalidInput;
  if (out) *out = o;
  return Status::kOk;
}

// ---------------------------------------------------------- orientation prior
Status eval_orientation_prior(const Quadric& q, const Mat3& R_alpha, const Vec3& sigma, Prior3Eval* out) {
  if (!q.allFinite() || !is_rotation(q.R) || !is_rotation(R_alpha) || !sigma_ok(sigma)) return Status::kInvalidInput;
  // Ellipsoid symmetry: pick the sign-flipped prior frame closest to R.
  static const double kFlips[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  Vec3 best = Vec3::Zero();
  double best_n = -1.0;
  for (const auto& f : kFlips) {
    const Mat3 Ra = R_alpha * Vec3(f[0], f[1], f[2]).asDiagonal();
    const Vec3 r = so3::Log(Ra.transpose() * q.R);
    const double n = r.squaredNorm();
    if (best_n < 0.0 || n < best_n - 1e-12) {
      best = r;
      best_n = n;
    }
  }
  Eigen::Matrix<double, 3, 9> J = Eigen::Matrix<double, 3, 9>::Zero();
  J.leftCols<3>() = so3::JrInv(best);
  const Prior3Eval o = finish(best, sigma, J);
  if (!finite(o)) return Status::kInvalidInput;
  if (out) *out = o;
  return Status::kOk;
}

Status orientation_prior_target(std::uint8_t code, const Quadric& q0, const Vec3& up_world, const FactorParams& p,
                                OrientationTarget* out) {
  if (!q0.valid() || !up_world.allFinite() || !(up_world.norm() > 0.0) ||
      code > static_cast<std::uint8_t>(PriorOrientation::kUncertain))
    return Status::kInvalidInput;
  const Vec3 wz = up_world.normalized();
  const Vec3 s0 = q0.s;
  // |cos| of each initial axis with up.
  Vec3 vert;
  for (int k = 0; k < 3; ++k) vert(k) = std::fabs(q0.R.col(k).dot(wz));
  const std::array<int, 3> by_size = sort_permutation(s0);  // ascending semi-axis
  int ix = -1, iy = -1, iz = -1;  // initial axis assigned to each prior column
  auto others = [](int a, int* b, int* c) {
    *b = (a + 1) % 3;
    *c = (a + 2) % 3;
    if (*b > *c) {
      const int t = *b;
      *b = *c;
      *c = t;
    }
  };
  Vec3 x_dir = Vec3::Zero(), y_dir = Vec3::Zero();
  bool from_y = false;  // code 2 builds y first
  if (code == static_cast<std::uint8_t>(PriorOrientation::kVertical)) {  // vertical: longest along up; x = remaining axis with the larger horizontal part
    iz = by_size[2];
    int b = 0, c = 0;
    others(iz, &b, &c);
    ix = vert(b) <= vert(c) ? b : c;
    iy = ix == b ? c : b;
  } else if (code == static_cast<std::uint8_t>(PriorOrientation::kHorizontal)) {  // horizontal: x = longest projected; z = remaining axis closest to vertical
    ix = by_size[2];
    int b = 0, c = 0;
    others(ix, &b, &c);
    iz = vert(b) >= vert(c) ? b : c;
    iy = iz == b ? c : b;
  } else {  // uncertain: y = the axis closest to the x-y plane; z = remaining closest to vertical
    iy = 0;
    for (int k = 1; k < 3; ++k) {
      if (vert(k) < vert(iy)) iy = k;
    }
    int b = 0, c = 0;
    others(iy, &b, &c);
    iz = vert(b) >= vert(c) ? b : c;
    ix = iz == b ? c : b;
    from_y = true;
  }
  // Gram-Schmidt of the chosen axis onto the x-y plane; fall back to the other
  // horizontal candidate, then to any axis orthogonal to up, if it is vertical.
  auto project = [&](const Vec3& r, Vec3* o) {
    const Vec3 h = r - r.dot(wz) * wz;
    const double n = h.norm();
    if (!(n > 1e-9)) return false;
    *o = h / n;
    return true;
  };
  const int i_base = from_y ? iy : ix;
  const int i_alt = from_y ? ix : iy;
  Vec3 h;
  if (project(q0.R.col(i_base), &h)) {
    x_dir = from_y ? Vec3(h.cross(wz)) : h;
  } else if (project(q0.R.col(i_alt), &h)) {
    // The chosen axis is vertical: the other one fixes the yaw instead.
    x_dir = from_y ? h : Vec3(h.cross(wz));
  } else {
    project(std::fabs(wz.x()) < 0.9 ? Vec3(Vec3::UnitX()) : Vec3(Vec3::UnitY()), &x_dir);
  }
  y_dir = wz.cross(x_dir);
  OrientationTarget t;
  t.R_alpha.col(0) = x_dir;
  t.R_alpha.col(1) = y_dir;
  t.R_alpha.col(2) = wz;
  t.s << s0(ix), s0(iy), s0(iz);
  // Initial rotation with the same permutation, signs aligned with R_alpha.
  Vec3 cx = q0.R.col(ix), cy = q0.R.col(iy);
  if (cx.dot(x_dir) < 0.0) cx = -cx;
  if (cy.dot(y_dir) < 0.0) cy = -cy;
  t.R_init.col(0) = cx;
  t.R_init.col(1) = cy;
  t.R_init.col(2) = cx.cross(cy);
  t.sigma << p.k_x, p.k_y, p.k_z;
  if (!t.R_alpha.allFinite() || !t.R_init.allFinite()) return Status::kInvalidInput;
  if (out) *out = t;
  return Status::kOk;
}

}  // namespace objslam
