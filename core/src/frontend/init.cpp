#include "objslam/core/frontend/init.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "objslam/core/frontend/priors.hpp"

namespace objslam {

const char* to_string(InitSource s) {
  switch (s) {
    case InitSource::kDepth: return "depth";
    case InitSource::kClassPrior: return "class prior";
    case InitSource::kDefaultSize: return "default size";
    case InitSource::kTriangulated: return "triangulated";
  }
  return "unknown";
}

static bool box_ok(const Box& b) { return b.allFinite() && b[2] > b[0] && b[3] > b[1]; }
static bool intr_ok(const Intrinsics& K) {
  return K.fx > 0 && K.fy > 0 && std::isfinite(K.fx + K.fy + K.cx + K.cy) && K.width > 0 && K.height > 0;
}

bool box_touches_border(const Box& b, const Intrinsics& K, double margin_px) {
  return b[0] <= margin_px || b[1] <= margin_px || b[2] >= static_cast<double>(K.width) - margin_px ||
         b[3] >= static_cast<double>(K.height) - margin_px;
}

// Quantile of sorted a[0..n) by linear interpolation.
static double quantile(const double* a, int n, double q) {
  const double pos = q * static_cast<double>(n - 1);
  const int i = static_cast<int>(std::floor(pos));
  if (i >= n - 1) return a[n - 1];
  const double f = pos - static_cast<double>(i);
  return a[i] + f * (a[i + 1] - a[i]);
}

Status box_depth_stats(const Box& b, const DepthView& depth, const FrontendParams& p, DepthScratch* scratch,
                       DepthStats* out) {
  if (!scratch || !out || !box_ok(b) || !depth.valid()) return Status::kInvalidInput;
  const int u0 = std::max(0, static_cast<int>(std::ceil(b[0])));
  const int v0 = std::max(0, static_cast<int>(std::ceil(b[1])));
  const int u1 = std::min(depth.width - 1, static_cast<int>(std::floor(b[2])));
  const int v1 = std::min(depth.height - 1, static_cast<int>(std::floor(b[3])));
  if (u1 < u0 || v1 < v0) return Status::kNotFound;
  int max_samples = p.depth_max_samples;
  if (max_samples > static_cast<int>(kMaxDepthSamples)) max_samples = static_cast<int>(kMaxDepthSamples);
  if (max_samples < 1) max_samples = 1;
  const int nu = u1 - u0 + 1, nv = v1 - v0 + 1;
  int step = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(nu) * nv / max_samples)));
  if (step < 1) step = 1;
  while (((nu + step - 1) / step) * ((nv + step - 1) / step) > max_samples) ++step;
  // Centre the grid in the box.
  const int ou = u0 + ((nu - 1) % step) / 2, ov = v0 + ((nv - 1) % step) / 2;
  DepthStats st;
  int n = 0;
  for (int v = ov; v <= v1; v += step)
    for (int u = ou; u <= u1; u += step) {
      ++st.sampled;
      const double z = depth.at(u, v);
      if (!(z >= p.depth_min_m && z <= p.depth_max_m)) continue;
      scratch->z[static_cast<std::size_t>(n++)] = z;
    }
  st.valid = n;
  const int min_n = p.depth_min_samples < 1 ? 1 : p.depth_min_samples;
  if (n < min_n) {
    *out = st;
    return Status::kNotFound;
  }
  double* z = scratch->z.data();
  std::sort(z, z + n);
  st.q1 = quantile(z, n, 0.25);
  st.q3 = quantile(z, n, 0.75);
  const double iqr = st.q3 - st.q1;
  const double lo = st.q1 - p.depth_iqr_k * iqr, hi = st.q3 + p.depth_iqr_k * iqr;
  double sum = 0;
  double mn = 0;
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (z[i] < lo || z[i] > hi) continue;
    if (kept == 0) mn = z[i];  // sorted: the first kept is the minimum
    sum += z[i];
    ++kept;
  }
  if (kept == 0) {
    *out = st;
    return Status::kNotFound;
  }
  st.kept = kept;
  st.mean = sum / kept;
  st.min = mn;
  *out = st;
  return Status::kOk;
}

Status box_center_depth(const Box& b, const DepthView& depth, const FrontendParams& p, double* z) {
  if (!z || !box_ok(b) || !depth.valid()) return Status::kInvalidInput;
  constexpr int G = kCenterDepthGrid;
  const double uc = 0.5 * (b[0] + b[2]), vc = 0.5 * (b[1] + b[3]);
  const double hu = std::fmax(1.0, 0.05 * (b[2] - b[0])), hv = std::fmax(1.0, 0.05 * (b[3] - b[1]));
  std::array<double, G * G> zs{};
  int n = 0;
  for (int i = 0; i < G; ++i) {
    const int v = static_cast<int>(std::lround(vc + hv * (2.0 * i / (G - 1) - 1.0)));
    for (int j = 0; j < G; ++j) {
      const int u = static_cast<int>(std::lround(uc + hu * (2.0 * j / (G - 1) - 1.0)));
      const double d = depth.at(u, v);  // 0 outside the image
      if (d >= p.depth_min_m && d <= p.depth_max_m) zs[static_cast<std::size_t>(n++)] = d;
    }
  }
  if (2 * n <= G * G) return Status::kNotFound;
  std::sort(zs.begin(), zs.begin() + n);
  *z = (n % 2) ? zs[static_cast<std::size_t>(n / 2)]
               : 0.5 * (zs[static_cast<std::size_t>(n / 2 - 1)] + zs[static_cast<std::size_t>(n / 2)]);
  return Status::kOk;
}

Mat3 gravity_rectified_rotation(const Mat3& R_w_c, const Vec3& up_w) {
  Vec3 up = up_w;
  if (!up.allFinite() || !(up.norm() > 1e-9)) up = Vec3(0, 0, 1);
  up.normalize();
  const Vec3 zc = R_w_c.col(2), xc = R_w_c.col(0);
  Vec3 f = zc - zc.dot(up) * up;
  Vec3 x;
  if (f.norm() > 0.1) {
    f.normalize();
    x = f.cross(up);
  } else {
    x = xc - xc.dot(up) * up;
    if (!(x.norm() > 1e-6)) {
      // up is parallel to both (impossible for a rotation); any horizontal axis.
      x = std::fabs(up.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
      x = x - x.dot(up) * up;
    }
    x.normalize();
    f = up.cross(x);
  }
  Mat3 R;
  R.col(0) = x.normalized();
  R.col(2) = up;
  R.col(1) = up.cross(R.col(0));
  return R;
}

static bool up_ok(const Vec3& up) { return up.allFinite() && up.norm() > 1e-9; }

double depth_centroid_distance(const DepthStats& st, const Box& box, const Intrinsics& K, const ClassPrior* prior,
                               const FrontendParams& p, double* s_depth) {
  const double m = p.min_semi_axis_m;
  const double sw = std::fmax(m, 0.5 * (box[2] - box[0]) * st.mean / K.fx);
  const bool have_prior = prior && prior->has_size();
  const double sd_shape = have_prior ? 0.5 * std::fmin(prior->length, prior->width) : sw;
  if (!p.depth_centroid_behind_surface) {
    if (s_depth) *s_depth = std::fmax(m, st.mean - st.min);
    return st.mean;
  }
  const double sd = std::fmax(m, std::fmax(st.mean - st.min, sd_shape));
  if (s_depth) *s_depth = sd;
  return st.min + sd;
}

Status init_from_depth(const Box& box, const DepthView& depth, const Intrinsics& K, const Pose& T_w_c,
                       const Vec3& up_w, const FrontendParams& p, DepthScratch* scratch, InitResult* out,
                       const ClassPrior* prior, bool allow_border) {
  if (!out || !box_ok(box) || !intr_ok(K) || !T_w_c.allFinite() || !up_ok(up_w)) return Status::kInvalidInput;
  if (!allow_border && box_touches_border(box, K, p.border_margin_px)) return Status::kOutsideImage;
  DepthStats st;
  const Status s = box_depth_stats(box, depth, p, scratch, &st);
  if (s != Status::kOk) return s;
  // Depth sees the object's front surface only: its mean lies between the
  // front and the centre. The depth semi-axis is the larger of the visible
  // relief (mean - min) and the object's expected depth extent (the smaller
  // horizontal half-extent of its class prior, else the box's half width),
  // and the centroid sits that far behind the nearest surface point. Taking
  // the surface mean as the centroid put large objects half their depth too
  // near (demo: the refrigerator 0.5 m in front of its box and 4.8 cm thick).
  const double zs = st.mean;
  const double uc = 0.5 * (box[0] + box[2]), vc = 0.5 * (box[1] + box[3]);
  const double m = p.min_semi_axis_m;
  const double sw = std::fmax(m, 0.5 * (box[2] - box[0]) * zs / K.fx);
  const double sh = std::fmax(m, 0.5 * (box[3] - box[1]) * zs / K.fy);
  double sd = 0;
  const double z = depth_centroid_distance(st, box, K, prior, p, &sd);
  const Vec3 pc = backproject(K, uc, vc, z);
  InitResult r;
  r.q.R = gravity_rectified_rotation(T_w_c.R, up_w);
  r.q.t = T_w_c * pc;
  r.q.s = Vec3(sw, sd, sh);
  r.s_o = r.q.s;
  r.t_alpha = r.q.t;
  r.source = InitSource::kDepth;
  r.distance = z;
  r.stats = st;
  if (!r.q.allFinite()) return Status::kInvalidInput;
  *out = r;
  return Status::kOk;
}

Status init_from_prior(const Box& box, const Intrinsics& K, const Pose& T_w_c, const Vec3& up_w,
                       const ClassPrior* prior, const FrontendParams& p, InitResult* out, const Vec3* centroid_w) {
  if (!out || !box_ok(box) || !intr_ok(K) || !T_w_c.allFinite() || !up_ok(up_w)) return Status::kInvalidInput;
  if (box_touches_border(box, K, p.border_margin_px)) return Status::kOutsideImage;
  const double wpx = box[2] - box[0], hpx = box[3] - box[1];
  const double uc = 0.5 * (box[0] + box[2]), vc = 0.5 * (box[1] + box[3]);
  const bool have_prior = prior && prior->has_size();
  InitResult r;
  double z = 0;
  Vec3 t_w;
  if (centroid_w && centroid_w->allFinite() && (T_w_c.inverse() * *centroid_w).z() > p.depth_min_m) {
    t_w = *centroid_w;
    z = (T_w_c.inverse() * t_w).z();
    r.source = InitSource::kTriangulated;
  } else {
    if (have_prior) {
      const double zh = K.fy * prior->height / hpx;
      const double zw = K.fx * 0.5 * (prior->length + prior->width) / wpx;
      z = 0.5 * (zh + zw);
      r.source = InitSource::kClassPrior;
    } else {
      z = (wpx >= hpx ? K.fx / wpx : K.fy / hpx) * p.default_object_size_m;
      r.source = InitSource::kDefaultSize;
    }
    z = std::fmin(p.depth_max_m, std::fmax(p.depth_min_m, z));
    t_w = T_w_c * backproject(K, uc, vc, z);
  }
  const double m = p.min_semi_axis_m;
  Vec3 s;
  if (have_prior) {
    s = Vec3(0.5 * prior->length, 0.5 * prior->width, 0.5 * prior->height);
  } else {
    const double sw = 0.5 * wpx * z / K.fx, sh = 0.5 * hpx * z / K.fy;
    s = Vec3(sw, 0.5 * (sw + sh), sh);
  }
  for (int i = 0; i < 3; ++i) s[i] = std::fmax(m, s[i]);
  r.q.R = gravity_rectified_rotation(T_w_c.R, up_w);
  r.q.t = t_w;
  r.q.s = s;
  r.s_o = s;
  r.t_alpha = t_w;
  r.distance = z;
  if (!r.q.allFinite()) return Status::kInvalidInput;
  *out = r;
  return Status::kOk;
}

bool triangulate_rays(const Vec3& o1, const Vec3& d1, const Vec3& o2, const Vec3& d2, double min_baseline_m,
                      double min_angle_deg, Vec3* p) {
  if (!p || !o1.allFinite() || !o2.allFinite() || !d1.allFinite() || !d2.allFinite()) return false;
  const double n1 = d1.norm(), n2 = d2.norm();
  if (!(n1 > 1e-12) || !(n2 > 1e-12)) return false;
  const Vec3 a = d1 / n1, b = d2 / n2;
  if ((o2 - o1).norm() < min_baseline_m) return false;
  const double c = std::fmax(-1.0, std::fmin(1.0, a.dot(b)));
  if (std::acos(c) * 180.0 / M_PI < min_angle_deg) return false;
  // Closest points o1 + s a, o2 + t b.
  const Vec3 w = o1 - o2;
  const double den = 1.0 - c * c;
  if (!(den > 1e-12)) return false;
  const double s = (c * b.dot(w) - a.dot(w)) / den;
  const double t = (b.dot(w) - c * a.dot(w)) / den;
  if (!(s > 0) || !(t > 0)) return false;
  const Vec3 x = 0.5 * ((o1 + s * a) + (o2 + t * b));
  if (!x.allFinite()) return false;
  *p = x;
  return true;
}

}  // namespace objslam
