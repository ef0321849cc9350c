// Predicted box β(x, q) with truncation and exact Jacobians (paper §III-A,
// Eq. (2)). See box.hpp and docs/GEOMETRY.md for the equations.
#include "objslam/core/geometry/box.hpp"

#include <array>
#include <Eigen/Geometry>  // cross()
#include <cmath>

namespace objslam {

namespace {

using Row5 = Eigen::Matrix<double, 1, 5>;
using Mat5x15 = Eigen::Matrix<double, 5, 15>;

// Ellipse parameters k = (cx, cy, a, b, d), A = [a b; b d].
struct ConicParams {
  double cx = 0, cy = 0, a = 1, b = 0, d = 1;
};

// A candidate point of the truncated region with d(x, y)/dk.
struct Candidate {
  double x = 0, y = 0;
  Row5 dx = Row5::Zero(), dy = Row5::Zero();
};

// At most 4 tangent points, 8 border intersections, 4 corners.
struct CandidateSet {
  std::array<Candidate, 16> c{};
  int n = 0;
  void add(const Candidate& v) {
    if (n < 16) c[static_cast<std::size_t>(n++)] = v;
  }
};

bool ellipse_ok(const ConicParams& k) {
  const double D = k.a * k.d - k.b * k.b;
  return std::isfinite(k.cx) && std::isfinite(k.cy) && std::isfinite(k.a) && std::isfinite(k.b) &&
         std::isfinite(k.d) && k.a > 0.0 && k.d > 0.0 && D > 0.0 && std::isfinite(D);
}

// Tangent points: x-extremes c + σ A e1 / sqrt(a), y-extremes c + σ A e2 / sqrt(d).
void tangent_points(const ConicParams& k, std::array<Candidate, 4>* t) {
  const double sa = std::sqrt(k.a), sd = std::sqrt(k.d);
  for (int i = 0; i < 2; ++i) {
    const double sg = i == 0 ? -1.0 : 1.0;
    Candidate& cx = (*t)[static_cast<std::size_t>(i)];  // x-extreme (0: xmin, 1: xmax)
    cx.x = k.cx + sg * sa;
    cx.y = k.cy + sg * k.b / sa;
    cx.dx << 1.0, 0.0, sg / (2.0 * sa), 0.0, 0.0;
    cx.dy << 0.0, 1.0, -sg * k.b / (2.0 * k.a * sa), sg / sa, 0.0;
    Candidate& cy = (*t)[static_cast<std::size_t>(2 + i)];  // y-extreme (2: ymin, 3: ymax)
    cy.y = k.cy + sg * sd;
    cy.x = k.cx + sg * k.b / sd;
    cy.dy << 0.0, 1.0, 0.0, 0.0, sg / (2.0 * sd);
    cy.dx << 1.0, 0.0, 0.0, sg / sd, -sg * k.b / (2.0 * k.d * sd);
  }
}

// Intersections of the ellipse with the line u = X, u being the coordinate
// with centre cu and shape entry au (the other coordinate: cv, av).
// (v - cv) = (b du + τ sqrt(g)) / au, du = X - cu, g = D (au - du^2), D = au av - b^2.
// Only real intersections (g > 0, never clamped). Derivatives are returned in
// the local order (cu, cv, au, b, av). Returns the number of points (0 or 2).
int line_intersections(double cu, double cv, double au, double b, double av, double X, std::array<double, 2>* v,
                       std::array<Row5, 2>* dv) {
  const double D = au * av - b * b;
  const double du = X - cu;
  const double h = au - du * du;
  const double g = D * h;
  if (!(g > 0.0) || !std::isfinite(g)) return 0;
  const double sg = std::sqrt(g);
  const double g_cu = 2.0 * D * du;
  const double g_au = av * h + D;
  const double g_b = -2.0 * b * h;
  const double g_av = au * h;
  for (int i = 0; i < 2; ++i) {
    const double tau = i == 0 ? -1.0 : 1.0;
    const double N = b * du + tau * sg;
    (*v)[static_cast<std::size_t>(i)] = cv + N / au;
    const double f = tau / (2.0 * sg);
    Row5& r = (*dv)[static_cast<std::size_t>(i)];
    r(0) = (-b + f * g_cu) / au;
    r(1) = 1.0;
    r(2) = (f * g_au) / au - N / (au * au);
    r(3) = (du + f * g_b) / au;
    r(4) = (f * g_av) / au;
  }
  return 2;
}

bool inside_image(double x, double y, double W, double H) { return x >= 0.0 && x <= W && y >= 0.0 && y <= H; }

// Candidates of (ellipse ∩ [0,W]x[0,H]).
void truncated_candidates(const ConicParams& k, double W, double H, CandidateSet* cs) {
  std::array<Candidate, 4> t;
  tangent_points(k, &t);
  for (const Candidate& c : t) {
    if (inside_image(c.x, c.y, W, H)) cs->add(c);
  }
  std::array<double, 2> v;
  std::array<Row5, 2> dv;
  // Vertical borders x = 0, x = W: local order (cx, cy, a, b, d) is k's order.
  for (const double X : {0.0, W}) {
    const int n = line_intersections(k.cx, k.cy, k.a, k.b, k.d, X, &v, &dv);
    for (int i = 0; i < n; ++i) {
      const double y = v[static_cast<std::size_t>(i)];
      if (y < 0.0 || y > H) continue;
      Candidate c;
      c.x = X;
      c.y = y;
      c.dy = dv[static_cast<std::size_t>(i)];
      cs->add(c);
    }
  }
  // Horizontal borders y = 0, y = H: local order (cy, cx, d, b, a) -> k order.
  for (const double Y : {0.0, H}) {
    const int n = line_intersections(k.cy, k.cx, k.d, k.b, k.a, Y, &v, &dv);
    for (int i = 0; i < n; ++i) {
      const double x = v[static_cast<std::size_t>(i)];
      if (x < 0.0 || x > W) continue;
      const Row5& l = dv[static_cast<std::size_t>(i)];
      Candidate c;
      c.y = Y;
      c.x = x;
      c.dx << l(1), l(0), l(4), l(3), l(2);
      cs->add(c);
    }
  }
  // Image corners inside the ellipse (constant: zero derivative).
  Ellipse2 e;
  e.c << k.cx, k.cy;
  e.A << k.a, k.b, k.b, k.d;
  for (const double X : {0.0, W}) {
    for (const double Y : {0.0, H}) {
      if (e.contains(Vec2(X, Y))) {
        Candidate c;
        c.x = X;
        c.y = Y;
        cs->add(c);
      }
    }
  }
}

// Bounding box of the candidates, with the rows of d(box)/dk. The first
// candidate attaining an extreme wins (deterministic).
bool candidates_box(const CandidateSet& cs, Box* box, Eigen::Matrix<double, 4, 5>* J) {
  if (cs.n == 0) return false;
  int i0 = 0, i1 = 0, i2 = 0, i3 = 0;
  for (int i = 1; i < cs.n; ++i) {
    const Candidate& c = cs.c[static_cast<std::size_t>(i)];
    if (c.x < cs.c[static_cast<std::size_t>(i0)].x) i0 = i;
    if (c.y < cs.c[static_cast<std::size_t>(i1)].y) i1 = i;
    if (c.x > cs.c[static_cast<std::size_t>(i2)].x) i2 = i;
    if (c.y > cs.c[static_cast<std::size_t>(i3)].y) i3 = i;
  }
  const Candidate& a = cs.c[static_cast<std::size_t>(i0)];
  const Candidate& b = cs.c[static_cast<std::size_t>(i1)];
  const Candidate& c = cs.c[static_cast<std::size_t>(i2)];
  const Candidate& d = cs.c[static_cast<std::size_t>(i3)];
  (*box) << a.x, b.y, c.x, d.y;
  if (!((*box)(2) > (*box)(0)) || !((*box)(3) > (*box)(1))) return false;  // empty or a single point/segment
  if (J) {
    J->row(0) = a.dx;
    J->row(1) = b.dy;
    J->row(2) = c.dx;
    J->row(3) = d.dy;
  }
  return true;
}

// Ellipse parameters of the projected quadric and dk/d(pose rho, phi, quadric theta, t, s).
// C* = K G K^T, G = R_c S^2 R_c^T - t_c t_c^T (quadric in the camera frame).
Status projected_conic(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, ConicParams* k, Mat5x15* J) {
  const Status st = check_projectable(T_w_c, q, K);
  if (st != Status::kOk) return st;
  const Mat3 Rc = T_w_c.R.transpose() * q.R;
  const Vec3 tc = T_w_c.R.transpose() * (q.t - T_w_c.t);
  const Vec3 s2 = q.s.cwiseAbs2();
  const Mat3 E = Rc * s2.asDiagonal() * Rc.transpose();
  const Mat3 G = E - tc * tc.transpose();
  const Mat3 Km = K.K();
  const Mat3 C = Km * G * Km.transpose();
  const double c22 = C(2, 2);  // = h^2 - z_c^2 < 0 in front of the camera
  if (!(c22 < 0.0) || !C.allFinite()) return Status::kNotEllipse;
  const Mat3 Cn = C / c22;
  ConicParams p;
  p.cx = Cn(0, 2);
  p.cy = Cn(1, 2);
  p.a = p.cx * p.cx - Cn(0, 0);
  p.b = p.cx * p.cy - 0.5 * (Cn(0, 1) + Cn(1, 0));
  p.d = p.cy * p.cy - Cn(1, 1);
  if (!ellipse_ok(p)) return Status::kNotEllipse;
  if (J) {
    const Mat3 S2 = s2.asDiagonal();
    for (int j = 0; j < 15; ++j) {
      Mat3 dG = Mat3::Zero();
      Vec3 dtc = Vec3::Zero();
      const int a = j % 3;
      const Vec3 e = Vec3::Unit(a);
      if (j < 3) {  // camera rho: t_c <- t_c - rho
        dtc = -e;
      } else if (j < 6) {  // camera phi: R_c <- Exp(-phi) R_c, t_c <- t_c + [t_c]x phi
        const Mat3 W = so3::hat(e);
        dG = -W * E + E * W;
        dtc = tc.cross(e);
      } else if (j < 9) {  // quadric theta: R_c <- R_c Exp(theta)
        const Mat3 W = so3::hat(e);
        dG = Rc * (W * S2 - S2 * W) * Rc.transpose();
      } else if (j < 12) {  // quadric t: t_c <- t_c + R_wc^T dt
        dtc = T_w_c.R.row(a).transpose();
      } else {  // semi-axis s_a: E <- E + 2 s_a r_a r_a^T ds
        dG = 2.0 * q.s(a) * Rc.col(a) * Rc.col(a).transpose();
      }
      dG -= dtc * tc.transpose() + tc * dtc.transpose();
      const Mat3 dC = Km * dG * Km.transpose();
      const Mat3 dCn = (dC - Cn * dC(2, 2)) / c22;
      const double dcx = dCn(0, 2), dcy = dCn(1, 2);
      (*J)(0, j) = dcx;
      (*J)(1, j) = dcy;
      (*J)(2, j) = 2.0 * p.cx * dcx - dCn(0, 0);
      (*J)(3, j) = p.cy * dcx + p.cx * dcy - 0.5 * (dCn(0, 1) + dCn(1, 0));
      (*J)(4, j) = 2.0 * p.cy * dcy - dCn(1, 1);
    }
    if (!J->allFinite()) return Status::kNotEllipse;
  }
  *k = p;
  return Status::kOk;
}

Status finish(const Box& b, const Eigen::Matrix<double, 4, 5>& db_dk, const Mat5x15* Jk, Box* box,
              Eigen::Matrix<double, 4, 6>* d_pose, Eigen::Matrix<double, 4, 9>* d_q) {
  if (!b.allFinite()) return Status::kNotEllipse;
  Eigen::Matrix<double, 4, 15> J15 = Eigen::Matrix<double, 4, 15>::Zero();
  if (Jk) {
    J15 = db_dk * (*Jk);
    if (!J15.allFinite()) return Status::kNotEllipse;
  }
  if (box) *box = b;
  if (d_pose) *d_pose = J15.leftCols<6>();
  if (d_q) *d_q = J15.rightCols<9>();
  return Status::kOk;
}

}  // namespace

BoxMask border_mask(const Box& m, const Intrinsics& K, double margin_px) {
  BoxMask mask;
  const double W = K.width, H = K.height;
  mask.use[0] = !(m(0) <= margin_px);
  mask.use[1] = !(m(1) <= margin_px);
  mask.use[2] = !(m(2) >= W - margin_px);
  mask.use[3] = !(m(3) >= H - margin_px);
  return mask;
}

Status predict_box(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                   Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  const bool want_J = d_box_d_pose != nullptr || d_box_d_q != nullptr;
  ConicParams k;
  Mat5x15 Jk;
  const Status st = projected_conic(T_w_c, q, K, &k, want_J ? &Jk : nullptr);
  if (st != Status::kOk) return st;
  CandidateSet cs;
  truncated_candidates(k, static_cast<double>(K.width), static_cast<double>(K.height), &cs);
  Box b;
  Eigen::Matrix<double, 4, 5> db_dk;
  if (!candidates_box(cs, &b, &db_dk)) return Status::kOutsideImage;
  return finish(b, db_dk, want_J ? &Jk : nullptr, box, d_box_d_pose, d_box_d_q);
}

Status predict_box_untruncated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                               Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  const bool want_J = d_box_d_pose != nullptr || d_box_d_q != nullptr;
  ConicParams k;
  Mat5x15 Jk;
  const Status st = projected_conic(T_w_c, q, K, &k, want_J ? &Jk : nullptr);
  if (st != Status::kOk) return st;
  std::array<Candidate, 4> t;
  tangent_points(k, &t);
  Box b;
  b << t[0].x, t[2].y, t[1].x, t[3].y;
  Eigen::Matrix<double, 4, 5> db_dk;
  db_dk.row(0) = t[0].dx;
  db_dk.row(1) = t[2].dy;
  db_dk.row(2) = t[1].dx;
  db_dk.row(3) = t[3].dy;
  return finish(b, db_dk, want_J ? &Jk : nullptr, box, d_box_d_pose, d_box_d_q);
}

Status truncated_ellipse_box(const Ellipse2& e, int width, int height, Box* box) {
  if (!e.c.allFinite() || !e.A.allFinite() || width <= 0 || height <= 0) return Status::kInvalidInput;
  ConicParams k;
  k.cx = e.c(0);
  k.cy = e.c(1);
  k.a = e.A(0, 0);
  k.b = 0.5 * (e.A(0, 1) + e.A(1, 0));
  k.d = e.A(1, 1);
  if (!ellipse_ok(k)) return Status::kNotEllipse;
  CandidateSet cs;
  truncated_candidates(k, static_cast<double>(width), static_cast<double>(height), &cs);
  Box b;
  if (!candidates_box(cs, &b, nullptr)) return Status::kOutsideImage;
  if (!b.allFinite()) return Status::kNotEllipse;
  if (box) *box = b;
  return Status::kOk;
}

bool box_valid(const Box& b) { return b.allFinite() && b(2) > b(0) && b(3) > b(1); }

double box_area(const Box& b) { return box_valid(b) ? (b(2) - b(0)) * (b(3) - b(1)) : 0.0; }

double box_iou(const Box& a, const Box& b) {
  if (!box_valid(a) || !box_valid(b)) return 0.0;
  const double w = std::fmin(a(2), b(2)) - std::fmax(a(0), b(0));
  const double h = std::fmin(a(3), b(3)) - std::fmax(a(1), b(1));
  if (!(w > 0.0) || !(h > 0.0)) return 0.0;
  const double inter = w * h;
  const double uni = box_area(a) + box_area(b) - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

}  // namespace objslam
