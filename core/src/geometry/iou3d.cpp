// Exact oriented 3-D box IoU by convex clipping (see iou3d.hpp).
//
// Box B is expressed in box A's frame, where A = {x : |x_k| <= h_k}. B's
// polyhedron (6 outward-wound quads) is clipped successively by A's six
// half-spaces n.x <= d (Sutherland-Hodgman per face); the points on the
// cutting plane close the cut with a new cap face, ordered counter-clockwise
// about n. The volume of the convex result is (divergence theorem)
//     V = 1/6 sum_faces sum_i v_0 . (v_i x v_{i+1}).
#include "objslam/core/geometry/iou3d.hpp"

#include <array>
#include <Eigen/Geometry>  // cross()
#include <cmath>
#include <utility>

namespace objslam {

namespace {

constexpr int kMaxVerts = 24;  // a quad clipped 6 times has <= 10; a cap <= 12 (+ later clips)
constexpr int kMaxFaces = 14;  // 6 + one cap per clipping plane

struct Polygon {
  std::array<Vec3, kMaxVerts> v{};
  int n = 0;
  void push(const Vec3& p) {
    if (n < kMaxVerts) v[static_cast<std::size_t>(n++)] = p;
  }
};

struct Polyhedron {
  std::array<Polygon, kMaxFaces> f{};
  int n = 0;
};

bool lex_less(const Vec3& a, const Vec3& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

// Point of segment PQ on the plane; computed from the lexicographically
// smaller endpoint so both faces sharing the edge get the same bits.
Vec3 cut(const Vec3& P, double sP, const Vec3& Q, double sQ) {
  if (lex_less(Q, P)) return cut(Q, sQ, P, sP);
  return P + (Q - P) * (sP / (sP - sQ));
}

void make_box(const Pose& T, const Vec3& h, Polyhedron* out) {
  out->n = 0;
  for (int k = 0; k < 3; ++k) {
    for (int sg = -1; sg <= 1; sg += 2) {
      const int u = (k + 1) % 3, w = (k + 2) % 3;  // e_u x e_w = e_k
      static const double kU[4] = {1, -1, -1, 1};
      static const double kW[4] = {1, 1, -1, -1};
      Polygon& f = out->f[static_cast<std::size_t>(out->n++)];
      f.n = 0;
      for (int i = 0; i < 4; ++i) {
        const int j = sg > 0 ? i : 3 - i;  // reverse the winding on the negative face
        Vec3 l = Vec3::Zero();
        l(k) = sg * h(k);
        l(u) = kU[j] * h(u);
        l(w) = kW[j] * h(w);
        f.push(T * l);
      }
    }
  }
}

// Keeps n.x <= d. A plane that does not cut (no vertex strictly outside)
// leaves the polyhedron as it is, so a face lying in the plane is never
// doubled by a cap; no vertex strictly inside empties it.
void clip(const Polyhedron& in, const Vec3& n, double d, double eps, Polyhedron* out) {
  double s_min = 0.0, s_max = 0.0;
  bool first = true;
  for (int fi = 0; fi < in.n; ++fi) {
    const Polygon& f = in.f[static_cast<std::size_t>(fi)];
    for (int i = 0; i < f.n; ++i) {
      const double s = n.dot(f.v[static_cast<std::size_t>(i)]) - d;
      s_min = first ? s : std::fmin(s_min, s);
      s_max = first ? s : std::fmax(s_max, s);
      first = false;
    }
  }
  if (s_max <= eps) {
    *out = in;
    return;
  }
  out->n = 0;
  if (s_min >= -eps) return;
  Polygon cap;
  auto cap_add = [&](const Vec3& p) {
    for (int i = 0; i < cap.n; ++i) {
      if ((cap.v[static_cast<std::size_t>(i)] - p).cwiseAbs().maxCoeff() <= eps) return;
    }
    cap.push(p);
  };
  for (int fi = 0; fi < in.n; ++fi) {
    const Polygon& f = in.f[static_cast<std::size_t>(fi)];
    Polygon g;
    for (int i = 0; i < f.n; ++i) {
      const Vec3& P = f.v[static_cast<std::size_t>(i)];
      const Vec3& Q = f.v[static_cast<std::size_t>((i + 1) % f.n)];
      double sP = n.dot(P) - d, sQ = n.dot(Q) - d;
      if (std::fabs(sP) <= eps) sP = 0.0;
      if (std::fabs(sQ) <= eps) sQ = 0.0;
      if (sP <= 0.0) g.push(P);
      if (sP == 0.0) cap_add(P);
      if ((sP < 0.0 && sQ > 0.0) || (sP > 0.0 && sQ < 0.0)) {
        const Vec3 I = cut(P, sP, Q, sQ);
        g.push(I);
        cap_add(I);
      }
    }
    if (g.n >= 3 && out->n < kMaxFaces) out->f[static_cast<std::size_t>(out->n++)] = g;
  }
  if (cap.n < 3 || out->n >= kMaxFaces) return;
  // Order the cap counter-clockwise about n (outward normal of the kept part).
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < cap.n; ++i) c += cap.v[static_cast<std::size_t>(i)];
  c /= static_cast<double>(cap.n);
  const Vec3 a = std::fabs(n.x()) < 0.9 ? Vec3(Vec3::UnitX()) : Vec3(Vec3::UnitY());
  const Vec3 u = (a - a.dot(n) * n).normalized();
  const Vec3 w = n.cross(u);
  std::array<double, kMaxVerts> ang{};
  for (int i = 0; i < cap.n; ++i) {
    const Vec3 r = cap.v[static_cast<std::size_t>(i)] - c;
    ang[static_cast<std::size_t>(i)] = std::atan2(r.dot(w), r.dot(u));
  }
  for (int i = 1; i < cap.n; ++i) {  // insertion sort by angle
    for (int j = i; j > 0 && ang[static_cast<std::size_t>(j)] < ang[static_cast<std::size_t>(j - 1)]; --j) {
      std::swap(ang[static_cast<std::size_t>(j)], ang[static_cast<std::size_t>(j - 1)]);
      std::swap(cap.v[static_cast<std::size_t>(j)], cap.v[static_cast<std::size_t>(j - 1)]);
    }
  }
  out->f[static_cast<std::size_t>(out->n++)] = cap;
}

double volume(const Polyhedron& p) {
  double v = 0.0;
  for (int fi = 0; fi < p.n; ++fi) {
    const Polygon& f = p.f[static_cast<std::size_t>(fi)];
    for (int i = 1; i + 1 < f.n; ++i) {
      v += f.v[0].dot(f.v[static_cast<std::size_t>(i)].cross(f.v[static_cast<std::size_t>(i + 1)]));
    }
  }
  return v / 6.0;
}

bool box_ok(const Pose& T, const Vec3& h) {
  return T.allFinite() && is_rotation(T.R) && h.allFinite() && h.minCoeff() > 0.0;
}

}  // namespace

double intersection_volume3d(const Pose& A, const Vec3& hA, const Pose& B, const Vec3& hB) {
  if (!box_ok(A, hA) || !box_ok(B, hB)) return 0.0;
  // B in A's frame.
  const Pose T_a_b = A.inverse() * B;
  // Quick reject: centres farther apart than the sum of circumradii.
  if (T_a_b.t.norm() > hA.norm() + hB.norm()) return 0.0;
  const double scale = hA.maxCoeff() + hB.maxCoeff() + T_a_b.t.cwiseAbs().maxCoeff();
  const double eps = 1e-12 * scale;
  Polyhedron p, q;
  make_box(T_a_b, hB, &p);
  for (int k = 0; k < 3; ++k) {
    for (int sg = -1; sg <= 1; sg += 2) {
      Vec3 n = Vec3::Zero();
      n(k) = sg;
      clip(p, n, hA(k), eps, &q);
      p = q;
      if (p.n < 4) return 0.0;
    }
  }
  const double v = volume(p);
  const double vmax = 8.0 * std::fmin(hA.prod(), hB.prod());
  if (!std::isfinite(v) || v <= 0.0) return 0.0;
  return std::fmin(v, vmax);
}

double iou3d(const Pose& A, const Vec3& hA, const Pose& B, const Vec3& hB) {
  const double inter = intersection_volume3d(A, hA, B, hB);
  if (!(inter > 0.0)) return 0.0;
  const double uni = 8.0 * hA.prod() + 8.0 * hB.prod() - inter;
  if (!(uni > 0.0)) return 0.0;
  const double iou = inter / uni;
  return std::fmin(1.0, std::fmax(0.0, iou));
}

}  // namespace objslam
