// Ray-casting renderer and detector model of the synthetic generator.
//
// Per frame: the room's six planes give every pixel a first depth; then each
// object is tested only inside its screen-space rectangle (from the projected
// quadric / box corners), closed-form ray/ellipsoid or slab ray/box, keeping
// the nearest surface (z-buffer) and its id. A last pass shades the visible
// surface with a procedural solid texture (value noise + checker, different
// per object) so that feature-based visual odometry has corners to track.
// Rays are parametrised by camera z (d = ((u-cx)/fx, (v-cy)/fy, 1)), so the
// ray parameter IS the depth-image value.
#include <algorithm>
#include <cmath>

#include "objslam/sim/synth.hpp"
#include "objslam/sim/synth_detmath.hpp"

namespace objslam::sim::synth {

namespace {

constexpr double kNear = 1e-3;

inline std::uint32_t hash3(int x, int y, int z, std::uint32_t seed) {
  std::uint32_t h = seed * 0x9E3779B1u;
  h ^= static_cast<std::uint32_t>(x) * 0x85EBCA77u;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<std::uint32_t>(y) * 0xC2B2AE3Du;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<std::uint32_t>(z) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}
inline double h01(std::uint32_t h) { return static_cast<double>(h >> 8) * (1.0 / 16777216.0); }

/// 3-D value noise in [0, 1) (trilinear, smoothstep weights).
double value_noise(double x, double y, double z, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy), iz = static_cast<int>(fz);
  double tx = x - fx, ty = y - fy, tz = z - fz;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  tz = tz * tz * (3 - 2 * tz);
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = h01(hash3(ix + a, iy + b, iz + d, seed));
  const double x00 = c[0][0][0] + (c[1][0][0] - c[0][0][0]) * tx;
  const double x10 = c[0][1][0] + (c[1][1][0] - c[0][1][0]) * tx;
  const double x01 = c[0][0][1] + (c[1][0][1] - c[0][0][1]) * tx;
  const double x11 = c[0][1][1] + (c[1][1][1] - c[0][1][1]) * tx;
  const double y0 = x00 + (x10 - x00) * ty, y1 = x01 + (x11 - x01) * ty;
  return y0 + (y1 - y0) * tz;
}

/// Texture brightness factor in about [0.3, 1] at point p (surface frame).
double texture(const Vec3& p, double cell, std::uint32_t seed) {
  const double inv = 1.0 / cell;
  const double n1 = value_noise(p(0) * inv, p(1) * inv, p(2) * inv, seed);
  const double inv2 = inv * 2.7;
  const double n2 = value_noise(p(0) * inv2, p(1) * inv2, p(2) * inv2, seed ^ 0x5bd1e995u);
  const double inv3 = inv * 0.25;
  const int chk = (static_cast<int>(std::floor(p(0) * inv3)) + static_cast<int>(std::floor(p(1) * inv3)) +
                   static_cast<int>(std::floor(p(2) * inv3))) & 1;
  const double v = 0.35 + 0.4 * n1 + 0.25 * n2;
  return chk ? v : 0.72 * v;
}

struct PlaneSurf {
  Vec3 n;  // inward normal (world)
  double d;  // n . x = d on the plane
  Vec3 colour;
  double cell;
  std::uint32_t seed;
};

std::vector<PlaneSurf> room_planes(const Vec3& room) {
  return {
      {Vec3(0, 0, 1), 0.0, Vec3(0.55, 0.45, 0.35), 0.05, 11u},        // floor
      {Vec3(0, 0, -1), -room(2), Vec3(0.85, 0.85, 0.8), 0.09, 12u},   // ceiling
      {Vec3(1, 0, 0), 0.0, Vec3(0.7, 0.75, 0.8), 0.07, 13u},          // wall x = 0
      {Vec3(-1, 0, 0), -room(0), Vec3(0.8, 0.75, 0.65), 0.07, 14u},   // wall x = X
      {Vec3(0, 1, 0), 0.0, Vec3(0.75, 0.8, 0.7), 0.07, 15u},          // wall y = 0
      {Vec3(0, -1, 0), -room(1), Vec3(0.7, 0.7, 0.8), 0.07, 16u},     // wall y = Y
  };
}

/// Camera-frame z range of an object; false if entirely behind.
void z_range(const Object& o, const Pose& T_c_w, double* zmin, double* zmax) {
  const Vec3 cc = dm::apply(T_c_w, o.c);
  const Mat3 Rc = dm::mul(T_c_w.R, o.R);
  double h;
  if (o.shape == Shape::kBox) {
    h = std::fabs(Rc(2, 0)) * o.half(0) + std::fabs(Rc(2, 1)) * o.half(1) + std::fabs(Rc(2, 2)) * o.half(2);
  } else {
    const double a = Rc(2, 0) * o.half(0), b = Rc(2, 1) * o.half(1), c = Rc(2, 2) * o.half(2);
    h = std::sqrt(a * a + b * b + c * c);
  }
  *zmin = cc(2) - h;
  *zmax = cc(2) + h;
}

// Per-object, per-frame ray setup: ray in the object's (scaled) frame is
// o_l + z * (M d_c), d_c = (x, y, 1).
struct ObjRay {
  Mat3 M;
  Vec3 o;
  Vec3 h;
  bool box;
};

inline double hit_object(const ObjRay& r, double x, double y) {
  const double dx = r.M(0, 0) * x + r.M(0, 1) * y + r.M(0, 2);
  const double dy = r.M(1, 0) * x + r.M(1, 1) * y + r.M(1, 2);
  const double dz = r.M(2, 0) * x + r.M(2, 1) * y + r.M(2, 2);
  if (!r.box) {
    const double a = dx * dx + dy * dy + dz * dz;
    const double b = r.o(0) * dx + r.o(1) * dy + r.o(2) * dz;  // half of b
    const double c = r.o(0) * r.o(0) + r.o(1) * r.o(1) + r.o(2) * r.o(2) - 1.0;
    const double disc = b * b - a * c;
    if (disc < 0) return -1;
    const double sq = std::sqrt(disc);
    const double t0 = (-b - sq) / a;
    if (t0 > kNear) return t0;
    const double t1 = (-b + sq) / a;
    return t1 > kNear ? t1 : -1;
  }
  double tmin = -1e300, tmax = 1e300;
  const double d[3] = {dx, dy, dz};
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (std::fabs(r.o(k)) > r.h(k)) return -1;
      continue;
    }
    double t1 = (-r.h(k) - r.o(k)) / d[k], t2 = (r.h(k) - r.o(k)) / d[k];
    if (t1 > t2) std::swap(t1, t2);
    tmin = std::max(tmin, t1);
    tmax = std::min(tmax, t2);
  }
  if (tmax < tmin) return -1;
  if (tmin > kNear) return tmin;
  return tmax > kNear ? tmax : -1;
}

ObjRay make_ray(const Object& o, const Pose& T_w_c) {
  ObjRay r;
  r.box = o.shape == Shape::kBox;
  const Mat3 Rt = o.R.transpose();
  r.M = dm::mul(Rt, T_w_c.R);
  r.o = dm::mul(Rt, Vec3(T_w_c.t - o.c));
  r.h = o.half;
  if (!r.box) {
    for (int k = 0; k < 3; ++k) {
      r.M.row(k) /= o.half(k);
      r.o(k) /= o.half(k);
    }
  }
  return r;
}

inline std::uint8_t to8(double v) {
  const double x = std::floor(v * 255.0 + 0.5);
  return static_cast<std::uint8_t>(x < 0 ? 0 : (x > 255 ? 255 : x));
}

}  // namespace

double object_depth(const Object& o, const Pose& T_w_c, const Intrinsics& K, double u, double v) {
  const ObjRay r = make_ray(o, T_w_c);
  return hit_object(r, (u - K.cx) / K.fx, (v - K.cy) / K.fy);
}

bool projected_box(const Object& o, const Pose& T_w_c, const Intrinsics& K, Box* box) {
  const Pose T_c_w = dm::inverse(T_w_c);
  double zmin, zmax;
  z_range(o, T_c_w, &zmin, &zmax);
  if (zmin <= kNear) return false;
  if (o.shape == Shape::kBox) {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (int k = 0; k < 8; ++k) {
      const Vec3 pl((k & 1 ? 1 : -1) * o.half(0), (k & 2 ? 1 : -1) * o.half(1), (k & 4 ? 1 : -1) * o.half(2));
      const Vec3 pc = dm::apply(T_c_w, Vec3(o.c + dm::mul(o.R, pl)));
      const double u = K.fx * pc(0) / pc(2) + K.cx, v = K.fy * pc(1) / pc(2) + K.cy;
      x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
    }
    *box = Box(x0, y0, x1, y1);
    return true;
  }
  // Dual conic C = P Q* P^T with Q* = Z diag(s^2, -1) Z^T, in camera frame:
  // C = K (A - c c^T) K^T with A = Rc S^2 Rc^T, c the centre (camera frame).
  const Mat3 Rc = dm::mul(T_c_w.R, o.R);
  const Vec3 cc = dm::apply(T_c_w, o.c);
  Mat3 RS = Rc;
  for (int k = 0; k < 3; ++k) RS.col(k) *= o.half(k) * o.half(k);
  Mat3 A = dm::mul(RS, Mat3(Rc.transpose()));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) -= cc(i) * cc(j);
  const Mat3 Kc = K.K();
  const Mat3 C = dm::mul(dm::mul(Kc, A), Mat3(Kc.transpose()));
  // tangent lines x = u: C00 - 2u C02 + u^2 C22 = 0 (C22 < 0 in front).
  const double dx = C(0, 2) * C(0, 2) - C(0, 0) * C(2, 2);
  const double dy = C(1, 2) * C(1, 2) - C(1, 1) * C(2, 2);
  if (dx < 0 || dy < 0 || C(2, 2) == 0) return false;
  const double ux0 = (C(0, 2) + std::sqrt(dx)) / C(2, 2), ux1 = (C(0, 2) - std::sqrt(dx)) / C(2, 2);
  const double vy0 = (C(1, 2) + std::sqrt(dy)) / C(2, 2), vy1 = (C(1, 2) - std::sqrt(dy)) / C(2, 2);
  *box = Box(std::min(ux0, ux1), std::min(vy0, vy1), std::max(ux0, ux1), std::max(vy0, vy1));
  return true;
}

namespace {

constexpr double kFar = 1e300;

/// The rays of every pixel (camera frame, z = 1) and, per pixel, the depth
/// along its ray and the index of what is nearest.
struct RayCast {
  int W = 0, H = 0;
  std::vector<double> xs, ys;
  std::vector<double> zbuf;
  std::vector<std::int16_t> id;  // >= 0 object index, -1 - k plane k, -100 none
};

RayCast make_ray_cast(const Intrinsics& K) {
  RayCast rc;
  rc.W = K.width;
  rc.H = K.height;
  const std::size_t N = static_cast<std::size_t>(rc.W) * static_cast<std::size_t>(rc.H);
  rc.zbuf.assign(N, kFar);
  rc.id.assign(N, -100);
  rc.xs.resize(static_cast<std::size_t>(rc.W));
  rc.ys.resize(static_cast<std::size_t>(rc.H));
  for (int u = 0; u < rc.W; ++u) rc.xs[static_cast<std::size_t>(u)] = (u - K.cx) / K.fx;
  for (int v = 0; v < rc.H; ++v) rc.ys[static_cast<std::size_t>(v)] = (v - K.cy) / K.fy;
  return rc;
}

/// The room's planes into the depth buffer.
void cast_planes(const std::vector<PlaneSurf>& planes, const Pose& T_w_c, RayCast& rc) {
  const int W = rc.W, H = rc.H;
  const Vec3& o = T_w_c.t;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const Vec3 nc = dm::tmul(T_w_c.R, planes[k].n);
    const double num = planes[k].d - dm::dot(planes[k].n, o);  // < 0 inside the room
    for (int v = 0; v < H; ++v) {
      const double y = rc.ys[static_cast<std::size_t>(v)];
      const double base = nc(1) * y + nc(2);
      std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
      for (int u = 0; u < W; ++u, ++idx) {
        const double den = nc(0) * rc.xs[static_cast<std::size_t>(u)] + base;
        if (den >= -1e-12) continue;
        const double t = num / den;
        if (t > kNear && t < rc.zbuf[idx]) {
          rc.zbuf[idx] = t;
          rc.id[idx] = static_cast<std::int16_t>(-1 - static_cast<int>(k));
        }
      }
    }
  }
}

/// The objects into the depth buffer, each inside its screen rectangle; their
/// silhouette sizes (occluded pixels included) into out.
void cast_objects(const Scene& scene, const Pose& T_w_c, RayCast& rc, Frame* out) {
  const Intrinsics& K = scene.K;
  const int W = rc.W, H = rc.H;
  const Pose T_c_w = dm::inverse(T_w_c);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const Object& ob = scene.objects[k];
    double zmin, zmax;
    z_range(ob, T_c_w, &zmin, &zmax);
    if (zmax <= kNear) continue;
    int u0 = 0, v0 = 0, u1 = W - 1, v1 = H - 1;
    Box b;
    if (zmin > kNear && projected_box(ob, T_w_c, K, &b)) {
      u0 = std::max(u0, static_cast<int>(std::floor(b(0))) - 1);
      v0 = std::max(v0, static_cast<int>(std::floor(b(1))) - 1);
      u1 = std::min(u1, static_cast<int>(std::ceil(b(2))) + 1);
      v1 = std::min(v1, static_cast<int>(std::ceil(b(3))) + 1);
    }
    if (u0 > u1 || v0 > v1) continue;
    const ObjRay r = make_ray(ob, T_w_c);
    int sil = 0;
    for (int v = v0; v <= v1; ++v) {
      const double y = rc.ys[static_cast<std::size_t>(v)];
      std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u0);
      for (int u = u0; u <= u1; ++u, ++idx) {
        const double t = hit_object(r, rc.xs[static_cast<std::size_t>(u)], y);
        if (t <= 0) continue;
        ++sil;
        if (t < rc.zbuf[idx]) {
          rc.zbuf[idx] = t;
          rc.id[idx] = static_cast<std::int16_t>(k);
        }
      }
    }
    out->silhouette_pixels[k] = sil;
  }
}

/// Surface normal (world), albedo and texture of object ob at world point p.
void object_surface(const Object& ob, const Vec3& p, Vec3* n, Vec3* albedo, double* tex) {
  const Vec3 pl = dm::tmul(ob.R, Vec3(p - ob.c));
  Vec3 nl;
  if (ob.shape == Shape::kBox) {
    int f = 0;
    double best = -1;
    for (int a = 0; a < 3; ++a) {
      const double q = std::fabs(pl(a)) / ob.half(a);
      if (q > best) best = q, f = a;
    }
    nl = Vec3::Zero();
    nl(f) = pl(f) < 0 ? -1.0 : 1.0;
  } else {
    nl = pl.cwiseQuotient(ob.half.cwiseProduct(ob.half));
  }
  *n = dm::unit(dm::mul(ob.R, nl));
  *albedo = ob.colour;
  *tex = texture(pl, ob.tex_scale, ob.tex_seed);
}

/// The colour of a pixel whose ray (camera frame dc) hits surface i at depth t:
/// textured albedo, ambient + Lambert (light) + view-angle terms.
void shade_pixel(const Scene& scene, const std::vector<PlaneSurf>& planes, const Pose& T_w_c, const Vec3& light,
                 int i, double t, const Vec3& dc, std::uint8_t* px) {
  const Vec3 dw = dm::mul(T_w_c.R, dc);
  const Vec3 p = T_w_c.t + t * dw;
  Vec3 n, albedo;
  double tex;
  if (i >= 0) {
    object_surface(scene.objects[static_cast<std::size_t>(i)], p, &n, &albedo, &tex);
  } else {
    const PlaneSurf& ps = planes[static_cast<std::size_t>(-1 - i)];
    n = ps.n;
    albedo = ps.colour;
    tex = texture(p, ps.cell, ps.seed);
  }
  const double view = std::fabs(dm::dot(n, dw)) / dm::norm(dw);
  const double lam = std::max(0.0, dm::dot(n, light));
  const double s = tex * (0.3 + 0.45 * lam + 0.25 * view);
  px[0] = to8(albedo(0) * s);
  px[1] = to8(albedo(1) * s);
  px[2] = to8(albedo(2) * s);
}

}  // namespace

void render(const Scene& scene, const Pose& T_w_c, Frame* out, bool shade) {
  const Intrinsics& K = scene.K;
  const int W = K.width, H = K.height;
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  out->width = W;
  out->height = H;
  out->depth.assign(N, 0.0);
  out->instance.assign(N, -1);
  const std::size_t no = scene.objects.size();
  out->visible_pixels.assign(no, 0);
  out->silhouette_pixels.assign(no, 0);
  out->visible_rect.assign(no, {W, H, -1, -1});
  RayCast rc = make_ray_cast(K);
  const std::vector<PlaneSurf> planes = room_planes(scene.spec.room);
  cast_planes(planes, T_w_c, rc);
  cast_objects(scene, T_w_c, rc, out);

  // Outputs: depth, mask, visible extents, colour.
  if (shade) out->rgb.assign(N * 3, 0);
  else out->rgb.clear();
  const Vec3 light = dm::unit(Vec3(0.35, 0.25, 1.0));
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
      const double t = rc.zbuf[idx] < kFar ? rc.zbuf[idx] : 0.0;
      out->depth[idx] = t;
      const int i = rc.id[idx];
      if (i >= 0) {
        out->instance[idx] = static_cast<std::int16_t>(i);
        const std::size_t ki = static_cast<std::size_t>(i);
        ++out->visible_pixels[ki];
        auto& r = out->visible_rect[ki];
        r[0] = std::min(r[0], u), r[1] = std::min(r[1], v), r[2] = std::max(r[2], u), r[3] = std::max(r[3], v);
      }
      if (!shade || i == -100) continue;
      const Vec3 dc(rc.xs[static_cast<std::size_t>(u)], rc.ys[static_cast<std::size_t>(v)], 1.0);
      shade_pixel(scene, planes, T_w_c, light, i, t, dc, &out->rgb[idx * 3]);
    }
  }
}

std::vector<SynthDetection> detect_exact(const Scene& scene, const Frame& frame) {
  std::vector<SynthDetection> out;
  for (std::size_t k = 0; k < scene.objects.size() && k < frame.visible_pixels.size(); ++k) {
    if (frame.visible_pixels[k] <= 0) continue;
    const auto& rc = frame.visible_rect[k];
    SynthDetection d;
    d.label = scene.objects[k].label;
    d.score = 1.0;
    d.instance = scene.objects[k].instance;
    d.box = Box(rc[0] - 0.5, rc[1] - 0.5, rc[2] + 0.5, rc[3] + 0.5);
    out.push_back(d);
  }
  return out;
}

std::vector<SynthDetection> detect(const Scene& scene, const Frame& frame, Rng* rng) {
  const SceneSpec& s = scene.spec;
  const double W = frame.width, H = frame.height;
  const double area_scale = (W * H) / (640.0 * 480.0);
  const double min_px = std::max(4.0, s.det_min_pixels * area_scale);
  const double pix_sigma = s.det_pixel_noise * W / 640.0;
  std::vector<SynthDetection> out;
  for (const SynthDetection& e : detect_exact(scene, frame)) {
    const std::size_t k = static_cast<std::size_t>(e.instance - 1);
    const double vis_px = frame.visible_pixels[k];
    // The draws happen for every visible object in a fixed order, whether
    // or not it ends up detected, so one object's fate never shifts another's.
    const double u_miss = rng->uniform(), u_conf = rng->uniform();
    const int pick = static_cast<int>(rng->raw() & 0x7fffffff);
    double nz[5];
    for (double& z : nz) z = rng->normal();
    if (vis_px < min_px) continue;
    const double vis = std::min(1.0, vis_px / std::max(1.0, static_cast<double>(frame.silhouette_pixels[k])));
    const double small = vis_px < 4 * min_px ? 0.3 * (1.0 - vis_px / (4 * min_px)) : 0.0;
    const double occ = 1.0 - vis;
    const double p_miss = s.det_miss + s.det_miss_occluded * occ * occ + small;
    if (u_miss < p_miss) continue;
    SynthDetection d = e;
    const double bw = e.box(2) - e.box(0), bh = e.box(3) - e.box(1);
    const double sx = pix_sigma + s.det_rel_noise * bw, sy = pix_sigma + s.det_rel_noise * bh;
    d.box(0) += sx * nz[0];
    d.box(1) += sy * nz[1];
    d.box(2) += sx * nz[2];
    d.box(3) += sy * nz[3];
    // Reported boxes stay inside [0, W-1] x [0, H-1] (readers reject
    // negative coordinates) and at least 1 px wide.
    d.box(0) = std::max(0.0, std::min(d.box(0), W - 2.0));
    d.box(1) = std::max(0.0, std::min(d.box(1), H - 2.0));
    d.box(2) = std::min(W - 1.0, std::max(d.box(2), d.box(0) + 1.0));
    d.box(3) = std::min(H - 1.0, std::max(d.box(3), d.box(1) + 1.0));
    const double size_f = std::min(1.0, vis_px / (8 * min_px));
    d.score = 0.35 + 0.6 * vis * (0.5 + 0.5 * size_f) + 0.05 * nz[4];
    if (u_conf < s.det_confusion) {
      const auto alt = confusable(d.label);
      if (!alt.empty()) {
        d.label = alt[static_cast<std::size_t>(pick) % alt.size()];
        d.score *= 0.8;
      }
    }
    d.score = std::min(0.99, std::max(0.05, d.score));
    out.push_back(d);
  }
  // False positives: three Bernoulli trials with rate/3 each.
  const auto& classes = class_table();
  for (int k = 0; k < 3; ++k) {
    const double u = rng->uniform();
    const double cxu = rng->uniform(), cyu = rng->uniform(), wu = rng->uniform(), hu = rng->uniform(), su = rng->uniform();
    const int li = rng->below(static_cast<int>(classes.size()));
    if (u >= s.det_false_positive / 3.0) continue;
    SynthDetection d;
    d.label = classes[static_cast<std::size_t>(li)].label;
    const double bw = W * (0.05 + 0.25 * wu), bh = H * (0.05 + 0.25 * hu);
    const double x0 = cxu * (W - 1.0 - bw), y0 = cyu * (H - 1.0 - bh);
    d.box = Box(x0, y0, x0 + bw, y0 + bh);
    d.score = 0.3 + 0.3 * su;
    d.instance = -1;
    out.push_back(d);
  }
  return out;
}

std::vector<std::uint16_t> depth_raw(const Scene& scene, const Frame& frame, std::size_t frame_index) {
  const SceneSpec& s = scene.spec;
  std::vector<std::uint16_t> out(frame.depth.size(), 0);
  Rng rng(stream_seed(scene.seed, 100 + frame_index));  // stream 100 + i: depth noise of frame i
  for (std::size_t k = 0; k < frame.depth.size(); ++k) {
    double z = frame.depth[k];
    if (!(z >= s.depth_min && z <= s.depth_max)) continue;
    if (s.depth_noise > 0) z += rng.normal(0.0, s.depth_noise * z * z);
    const double r = std::floor(z * s.depth_scale + 0.5);
    if (r >= 1 && r <= 65535) out[k] = static_cast<std::uint16_t>(r);
  }
  return out;
}

}  // namespace objslam::sim::synth
