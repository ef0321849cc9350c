// Predicted box β(x, q) with truncation and exact Jacobians (paper §III-A,
// Eq. (2)). See box.hpp and docs/GEOMETRY.md for the equations.
#include "objslam/core/geometry/box.hpp"

#include <array>
#include <Eigen/Geometry>  // cross()
#include <cmath>
#include <utility>

#include "objslam/core/geometry/so3.hpp"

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

// Indices of the points with the least x, least y, largest x and largest y
// (n >= 1). The first point attaining an extreme wins (deterministic).
template <typename Points>
std::array<std::size_t, 4> extremes(const Points& p, int n) {
  std::array<std::size_t, 4> e{0, 0, 0, 0};
  for (std::size_t i = 1; i < static_cast<std::size_t>(n); ++i) {
    if (p[i].x < p[e[0]].x) e[0] = i;
    if (p[i].y < p[e[1]].y) e[1] = i;
    if (p[i].x > p[e[2]].x) e[2] = i;
    if (p[i].y > p[e[3]].y) e[3] = i;
  }
  return e;
}

// Bounding box of the candidates, with the rows of d(box)/dk.
bool candidates_box(const CandidateSet& cs, Box* box, Eigen::Matrix<double, 4, 5>* J) {
  if (cs.n == 0) return false;
  const std::array<std::size_t, 4> e = extremes(cs.c, cs.n);
  const Candidate& a = cs.c[e[0]];
  const Candidate& b = cs.c[e[1]];
  const Candidate& c = cs.c[e[2]];
  const Candidate& d = cs.c[e[3]];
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

/// The six entries (00, 01, 11, 02, 12, 22) of a symmetric perturbation dG.
struct SymDelta {
  double d00, d01, d11, d02, d12, d22;
};

/// d(cx, cy, a, b, d)/dG of the normalised conic (K = I) for one symmetric
/// perturbation dG, given i = 1/g22 and the normalised centre. From
/// cx = g02/g22, cy = g12/g22, a = cx^2 - g00/g22, b = cx cy - g01/g22,
/// d = cy^2 - g11/g22.
inline void conic_column(const SymDelta& dG, const Mat3& G, double i, double cxn, double cyn, double* col) {
  const double dcx = i * (dG.d02 - cxn * dG.d22);
  const double dcy = i * (dG.d12 - cyn * dG.d22);
  col[0] = dcx;
  col[1] = dcy;
  col[2] = 2.0 * cxn * dcx - i * (dG.d00 - G(0, 0) * i * dG.d22);
  col[3] = cyn * dcx + cxn * dcy - i * (dG.d01 - 0.5 * (G(0, 1) + G(1, 0)) * i * dG.d22);
  col[4] = 2.0 * cyn * dcy - i * (dG.d11 - G(1, 1) * i * dG.d22);
}

/// N + N^T for N = [u]x M, M symmetric: column j of N is u x M.col(j). The
/// rotation perturbations of G all have this form, and only these six
/// entries enter conic_column: forming them directly replaces two general
/// 3x3 products per column (callgrind: projected_conic was the largest
/// part of a box evaluation).
inline SymDelta cross_sym(const Vec3& u, const Mat3& M) {
  const Vec3 n0 = u.cross(M.col(0)), n1 = u.cross(M.col(1)), n2 = u.cross(M.col(2));
  return SymDelta{2.0 * n0(0), n1(0) + n0(1), 2.0 * n1(1), n2(0) + n0(2), n2(1) + n1(2), 2.0 * n2(2)};
}

// Ellipse parameters of the projected quadric and dk/d(pose rho, phi, quadric theta, t, s).
// C* = K G K^T, G = R_c S^2 R_c^T - t_c t_c^T (quadric in the camera frame).
//
// With K = [fx 0 ppx; 0 fy ppy; 0 0 1] the pixel ellipse is an affine image of
// the normalised one (K = I): cx = fx cx_n + ppx, cy = fy cy_n + ppy,
// a = fx^2 a_n, b = fx fy b_n, d = fy^2 d_n. So the Jacobian is formed on the
// 3x3 G (no K products per column) and scaled per row; perf showed the former
// per-column K dG K^T products as a quarter of objslam-bench-system's time.
Status projected_conic(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, bool validated, ConicParams* k,
                       Mat5x15* J) {
  const Status st = validated ? check_projectable_validated(T_w_c, q, K) : check_projectable(T_w_c, q, K);
  if (st != Status::kOk) return st;
  const Mat3 Rc = T_w_c.R.transpose() * q.R;
  const Vec3 tc = T_w_c.R.transpose() * (q.t - T_w_c.t);
  const Vec3 s2 = q.s.cwiseAbs2();
  const Mat3 E = Rc * s2.asDiagonal() * Rc.transpose();
  const Mat3 G = E - tc * tc.transpose();
  const double g22 = G(2, 2);  // = h^2 - z_c^2 < 0 in front of the camera
  if (!(g22 < 0.0) || !G.allFinite()) return Status::kNotEllipse;
  const double i = 1.0 / g22;
  const double cxn = G(0, 2) * i, cyn = G(1, 2) * i;
  const double an = cxn * cxn - G(0, 0) * i;
  const double bn = cxn * cyn - 0.5 * (G(0, 1) + G(1, 0)) * i;
  const double dn = cyn * cyn - G(1, 1) * i;
  ConicParams p;
  p.cx = K.fx * cxn + K.cx;
  p.cy = K.fy * cyn + K.cy;
  p.a = K.fx * K.fx * an;
  p.b = K.fx * K.fy * bn;
  p.d = K.fy * K.fy * dn;
  if (!ellipse_ok(p)) return Status::kNotEllipse;
  if (J) {
    double col[5];
    const auto put = [&](int j) {
      for (int r = 0; r < 5; ++r) (*J)(r, j) = col[r];
    };
    for (int a = 0; a < 3; ++a) {
      const Vec3 e = Vec3::Unit(a);
      // camera rho: t_c <- t_c - rho, so dG = e t_c^T + t_c e^T.
      const SymDelta drho{a == 0 ? 2.0 * tc(0) : 0.0,
                          (a == 0 ? tc(1) : 0.0) + (a == 1 ? tc(0) : 0.0),
                          a == 1 ? 2.0 * tc(1) : 0.0,
                          (a == 0 ? tc(2) : 0.0) + (a == 2 ? tc(0) : 0.0),
                          (a == 1 ? tc(2) : 0.0) + (a == 2 ? tc(1) : 0.0),
                          a == 2 ? 2.0 * tc(2) : 0.0};
      conic_column(drho, G, i, cxn, cyn, col);
      put(a);
      // camera phi: R_c <- Exp(-phi) R_c, t_c <- Exp(-phi) t_c, so
      // G <- Exp(-phi) G Exp(phi): dG = G W - W G = -(N + N^T), N = [e]x G.
      SymDelta dphi = cross_sym(e, G);
      dphi = SymDelta{-dphi.d00, -dphi.d01, -dphi.d11, -dphi.d02, -dphi.d12, -dphi.d22};
      conic_column(dphi, G, i, cxn, cyn, col);
      put(3 + a);
      // quadric theta: R_c <- R_c Exp(theta): dE = W' E - E W' = N + N^T,
      // W' = [R_c e]x, N = W' E.
      conic_column(cross_sym(Rc.col(a), E), G, i, cxn, cyn, col);
      put(6 + a);
      // semi-axis s_a: E <- E + 2 s_a r_a r_a^T ds.
      const Vec3 r = Rc.col(a);
      const double c2 = 2.0 * q.s(a);
      const SymDelta ds{c2 * r(0) * r(0), c2 * r(0) * r(1), c2 * r(1) * r(1),
                        c2 * r(0) * r(2), c2 * r(1) * r(2), c2 * r(2) * r(2)};
      conic_column(ds, G, i, cxn, cyn, col);
      put(12 + a);
    }
    // quadric t: t_c <- t_c + R_wc^T dt, the negative of rho mapped by R_wc^T.
    J->middleCols<3>(9).noalias() = -J->leftCols<3>() * T_w_c.R.transpose();
    const double row_scale[5] = {K.fx, K.fy, K.fx * K.fx, K.fx * K.fy, K.fy * K.fy};
    for (int r = 0; r < 5; ++r) J->row(r) *= row_scale[r];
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
    // Coefficient-based: at 4x5x15 Eigen's default product took its blocked
    // GEMM path, 4x the instructions of the 300 multiply-adds.
    J15.noalias() = db_dk.lazyProduct(*Jk);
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

namespace {
/// Length of the overlap of [a0, a1] and [b0, b1].
double overlap(double a0, double a1, double b0, double b1) {
  return std::fmax(0.0, std::fmin(a1, b1) - std::fmax(a0, b0));
}
}  // namespace

int occluded_sides(const Box& b, const Box& o, double m, BoxMask* mask) {
  int n = 0;
  const double w = b(2) - b(0), h = b(3) - b(1);
  const bool spans_v = overlap(b(1), b(3), o(1), o(3)) >= 0.5 * h;
  const bool spans_h = overlap(b(0), b(2), o(0), o(2)) >= 0.5 * w;
  for (int k = 0; k < 4; ++k) {
    if (!mask->use[static_cast<std::size_t>(k)]) continue;
    const bool vertical_side = (k % 2) == 0;  // left or right: a vertical line
    const int c = vertical_side ? 0 : 1;      // its coordinate: x or y
    const double v = b(k);
    const bool inside = v >= o(c) - m && v <= o(c + 2) + m;
    if (inside && (vertical_side ? spans_v : spans_h)) {
      mask->use[static_cast<std::size_t>(k)] = false;
      ++n;
    }
  }
  return n;
}

namespace {
// The box of the projected conic with d(box)/dk: cut by the image border
// (truncated) or the conic's own tangent box.
bool conic_box(const ConicParams& k, const Intrinsics& K, bool truncated, Box* b,
               Eigen::Matrix<double, 4, 5>* db_dk) {
  if (truncated) {
    CandidateSet cs;
    truncated_candidates(k, static_cast<double>(K.width), static_cast<double>(K.height), &cs);
    return candidates_box(cs, b, db_dk);
  }
  std::array<Candidate, 4> t;
  tangent_points(k, &t);
  (*b) << t[0].x, t[2].y, t[1].x, t[3].y;
  db_dk->row(0) = t[0].dx;
  db_dk->row(1) = t[2].dy;
  db_dk->row(2) = t[1].dx;
  db_dk->row(3) = t[3].dy;
  return true;
}

// ---- box-shaped landmarks (QuadricShape::kBox) ------------------------------
// The image box of a box is the box of its eight projected corners
// p_w = t + R (s o sigma), sigma in {-1, 1}^3; truncated at the image border,
// it is the box of (projected hull ∩ image), whose vertices are projected
// corners inside the image, crossings of the 12 projected edges with the
// border lines (the hull's edges are among them; crossings of inner edges lie
// inside the hull and change nothing), and image corners inside the hull.
// Each is a closed-form function of the corners, so the Jacobians are exact
// (piecewise: which corner is extreme changes with the view, as the tangent
// point of an ellipse moves continuously).

/// A point in the image with d(x, y)/d(rho, phi, theta, t, s).
struct PointJ {
  double x = 0, y = 0;
  Eigen::Matrix<double, 1, 15> dx = Eigen::Matrix<double, 1, 15>::Zero(), dy = Eigen::Matrix<double, 1, 15>::Zero();
};

using CornerSet = std::array<PointJ, 8>;

inline Vec3 corner_sigma(int i) {
  return Vec3((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
}

// Projected corners (check_projectable has put every corner in front).
bool project_corners(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, bool want_J, CornerSet* cs) {
  const Mat3 Rt = T_w_c.R.transpose();
  const Mat3 RtR = Rt * q.R;  // object axes in the camera
  for (int i = 0; i < 8; ++i) {
    const Vec3 sg = corner_sigma(i);
    const Vec3 m = q.s.cwiseProduct(sg);
    const Vec3 pc = Rt * (q.t + q.R * m - T_w_c.t);
    if (!(pc(2) > kMinDepth) || !pc.allFinite()) return false;
    PointJ& P = (*cs)[static_cast<std::size_t>(i)];
    const double iz = 1.0 / pc(2);
    P.x = K.fx * pc(0) * iz + K.cx;
    P.y = K.fy * pc(1) * iz + K.cy;
    if (!want_J) continue;
    Eigen::Matrix<double, 2, 3> Jp;
    Jp << K.fx * iz, 0.0, -K.fx * pc(0) * iz * iz, 0.0, K.fy * iz, -K.fy * pc(1) * iz * iz;
    Eigen::Matrix<double, 3, 15> D;
    D.block<3, 3>(0, 0) = -Mat3::Identity();  // rho: p_c <- p_c - rho
    D.block<3, 3>(0, 3) = so3::hat(pc);        // phi: p_c <- Exp(-phi) p_c
    D.block<3, 3>(0, 6) = -RtR * so3::hat(m);  // theta: R <- R Exp(theta)
    D.block<3, 3>(0, 9) = Rt;                  // t
    D.block<3, 3>(0, 12) = RtR * sg.asDiagonal();  // s
    const Eigen::Matrix<double, 2, 15> J = Jp * D;
    P.dx = J.row(0);
    P.dy = J.row(1);
  }
  return true;
}

// Crossing of segment (a, b) with the line coordinate(c) = X (c = 0: x, 1: y)
// within the segment and within [0, lim] along the other coordinate.
bool segment_crossing(const PointJ& a, const PointJ& b, int c, double X, double lim, PointJ* out) {
  const double ua = c == 0 ? a.x : a.y, ub = c == 0 ? b.x : b.y;
  const double va = c == 0 ? a.y : a.x, vb = c == 0 ? b.y : b.x;
  const double du = ub - ua;
  if (!(std::fabs(du) > 1e-12)) return false;
  const double lam = (X - ua) / du;
  if (!(lam >= 0.0 && lam <= 1.0)) return false;
  const double v = va + lam * (vb - va);
  if (!(v >= 0.0 && v <= lim)) return false;
  const auto& dua = c == 0 ? a.dx : a.dy;
  const auto& dub = c == 0 ? b.dx : b.dy;
  const auto& dva = c == 0 ? a.dy : a.dx;
  const auto& dvb = c == 0 ? b.dy : b.dx;
  // v = va + lam (vb - va), lam = (X - ua) / (ub - ua).
  const Eigen::Matrix<double, 1, 15> dv =
      (1.0 - lam) * dva + lam * dvb + ((vb - va) / du) * ((lam - 1.0) * dua - lam * dub);
  PointJ p;
  if (c == 0) {
    p.x = X;
    p.y = v;
    p.dy = dv;
  } else {
    p.y = X;
    p.x = v;
    p.dx = dv;
  }
  *out = p;
  return true;
}

// True when the viewing ray of pixel (X, Y) meets the box (slab test in its
// frame; every corner is in front, so any meeting point is).
bool ray_hits_box(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, double X, double Y) {
  const Vec3 d = q.R.transpose() * (T_w_c.R * Vec3((X - K.cx) / K.fx, (Y - K.cy) / K.fy, 1.0));
  const Vec3 o = q.R.transpose() * (T_w_c.t - q.t);
  double lo = 0.0, hi = 1e300;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d(k)) < 1e-300) {
      if (std::fabs(o(k)) > q.s(k)) return false;
      continue;
    }
    double a = (-q.s(k) - o(k)) / d(k), b = (q.s(k) - o(k)) / d(k);
    if (a > b) std::swap(a, b);
    lo = std::fmax(lo, a);
    hi = std::fmin(hi, b);
    if (lo > hi) return false;
  }
  return true;
}

struct PointSet {
  std::array<PointJ, 60> p{};  // 8 corners, 12 edges x 4 borders, 4 image corners
  int n = 0;
  void add(const PointJ& v) {
    if (n < 60) p[static_cast<std::size_t>(n++)] = v;
  }
};

Status predict_cuboid(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, bool truncated, bool validated,
                      Box* box, Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  const Status st = validated ? check_projectable_validated(T_w_c, q, K) : check_projectable(T_w_c, q, K);
  if (st != Status::kOk) return st;
  const bool want_J = d_box_d_pose != nullptr || d_box_d_q != nullptr;
  CornerSet cs;
  if (!project_corners(T_w_c, q, K, want_J, &cs)) return Status::kBehindCamera;
  PointSet ps;
  const double W = K.width, H = K.height;
  for (const PointJ& p : cs) {
    if (!truncated || inside_image(p.x, p.y, W, H)) ps.add(p);
  }
  if (truncated) {
    for (int i = 0; i < 8; ++i) {
      for (int a = 0; a < 3; ++a) {
        const int j = i | (1 << a);
        if (j == i) continue;  // each edge once: from its corner with sigma_a = -1
        const PointJ& A = cs[static_cast<std::size_t>(i)];
        const PointJ& B = cs[static_cast<std::size_t>(j)];
        PointJ x;
        for (const double X : {0.0, W})
          if (segment_crossing(A, B, 0, X, H, &x)) ps.add(x);
        for (const double Y : {0.0, H})
          if (segment_crossing(A, B, 1, Y, W, &x)) ps.add(x);
      }
    }
    for (const double X : {0.0, W}) {
      for (const double Y : {0.0, H}) {
        if (!ray_hits_box(T_w_c, q, K, X, Y)) continue;
        PointJ c;
        c.x = X;
        c.y = Y;
        ps.add(c);
      }
    }
  }
  if (ps.n == 0) return Status::kOutsideImage;
  const std::array<std::size_t, 4> ex = extremes(ps.p, ps.n);
  const PointJ& a = ps.p[ex[0]];
  const PointJ& b = ps.p[ex[1]];
  const PointJ& c = ps.p[ex[2]];
  const PointJ& d = ps.p[ex[3]];
  Box bb;
  bb << a.x, b.y, c.x, d.y;
  if (!bb.allFinite()) return Status::kNotEllipse;
  if (!(bb(2) > bb(0)) || !(bb(3) > bb(1))) return Status::kOutsideImage;
  if (want_J) {
    Eigen::Matrix<double, 4, 15> J;
    J.row(0) = a.dx;
    J.row(1) = b.dy;
    J.row(2) = c.dx;
    J.row(3) = d.dy;
    if (!J.allFinite()) return Status::kNotEllipse;
    if (d_box_d_pose) *d_box_d_pose = J.leftCols<6>();
    if (d_box_d_q) *d_box_d_q = J.rightCols<9>();
  }
  if (box) *box = bb;
  return Status::kOk;
}

Status predict(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, bool truncated, bool validated, Box* box,
               Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  if (q.is_box()) return predict_cuboid(T_w_c, q, K, truncated, validated, box, d_box_d_pose, d_box_d_q);
  const bool want_J = d_box_d_pose != nullptr || d_box_d_q != nullptr;
  ConicParams k;
  Mat5x15 Jk;
  const Status st = projected_conic(T_w_c, q, K, validated, &k, want_J ? &Jk : nullptr);
  if (st != Status::kOk) return st;
  Box b;
  Eigen::Matrix<double, 4, 5> db_dk;
  if (!conic_box(k, K, truncated, &b, &db_dk)) return Status::kOutsideImage;
  return finish(b, db_dk, want_J ? &Jk : nullptr, box, d_box_d_pose, d_box_d_q);
}
}  // namespace

Status predict_box(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                   Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  return predict(T_w_c, q, K, true, false, box, d_box_d_pose, d_box_d_q);
}

Status predict_box_validated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                             Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  return predict(T_w_c, q, K, true, true, box, d_box_d_pose, d_box_d_q);
}

Status predict_box_untruncated(const Pose& T_w_c, const Quadric& q, const Intrinsics& K, Box* box,
                               Eigen::Matrix<double, 4, 6>* d_box_d_pose, Eigen::Matrix<double, 4, 9>* d_box_d_q) {
  return predict(T_w_c, q, K, false, false, box, d_box_d_pose, d_box_d_q);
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
  const double inter = overlap(a(0), a(2), b(0), b(2)) * overlap(a(1), a(3), b(1), b(3));
  if (!(inter > 0.0)) return 0.0;
  const double uni = box_area(a) + box_area(b) - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

double scaled_box_radius(const Box& b, double z, const Intrinsics& K, double k) {
  const double w = std::fabs(b(2) - b(0)) / K.fx, h = std::fabs(b(3) - b(1)) / K.fy;
  return k * 0.5 * z * std::sqrt(w * w + h * h);
}

}  // namespace objslam
