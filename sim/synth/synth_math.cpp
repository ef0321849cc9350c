// Bit-reproducible numerics of the synthetic generator: random variates from
// the raw mt19937_64 output and sin/cos/log from + - * / only, so the same
// seed gives the same bytes on x86-64 and aarch64 (libm's transcendental
// functions may round differently between architectures and versions).
#include <cmath>

#include "objslam/sim/synth.hpp"
#include "objslam/sim/synth_detmath.hpp"

namespace objslam::sim::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;
// pi/2 split in two parts (Cody-Waite): hi has 33 significant bits so k*hi is
// exact for |k| < 2^20.
constexpr double kPio2Hi = 1.57079632673412561417e+00;
constexpr double kPio2Lo = 6.07710050650619224932e-11;
constexpr double kLn2 = 0.693147180559945309417;

// sin and cos on |r| <= pi/4: Taylor series to degree 19/20 (error < 1e-17).
double sin_kernel(double r) {
  const double r2 = r * r;
  double term = r, sum = r;
  for (int k = 1; k <= 9; ++k) {
    term = -term * r2 / static_cast<double>((2 * k) * (2 * k + 1));
    sum += term;
  }
  return sum;
}
double cos_kernel(double r) {
  const double r2 = r * r;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k <= 10; ++k) {
    term = -term * r2 / static_cast<double>((2 * k - 1) * (2 * k));
    sum += term;
  }
  return sum;
}
// x = k pi/2 + r with |r| <= ~pi/4; returns k mod 4.
int reduce(double x, double* r) {
  const double k = std::floor(x * (2.0 / kPi) + 0.5);
  *r = (x - k * kPio2Hi) - k * kPio2Lo;
  const long long ki = static_cast<long long>(k);
  return static_cast<int>(((ki % 4) + 4) % 4);
}
}  // namespace

double det_sin(double x) {
  if (!std::isfinite(x)) return 0.0;
  double r;
  switch (reduce(x, &r)) {
    case 0: return sin_kernel(r);
    case 1: return cos_kernel(r);
    case 2: return -sin_kernel(r);
    default: return -cos_kernel(r);
  }
}

double det_cos(double x) {
  if (!std::isfinite(x)) return 1.0;
  double r;
  switch (reduce(x, &r)) {
    case 0: return cos_kernel(r);
    case 1: return -sin_kernel(r);
    case 2: return -cos_kernel(r);
    default: return sin_kernel(r);
  }
}

double det_log(double x) {
  if (!(x > 0.0) || !std::isfinite(x)) return x == 0.0 ? -745.0 : 0.0;
  int e = 0;
  double m = std::frexp(x, &e);  // exact: x = m 2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    --e;
  }
  // log(m) = 2 atanh(s), s = (m - 1)/(m + 1), |s| < 0.1716.
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  double term = s, sum = s;
  for (int k = 1; k <= 11; ++k) {
    term *= s2;
    sum += term / static_cast<double>(2 * k + 1);
  }
  return static_cast<double>(e) * kLn2 + 2.0 * sum;
}

double Rng::normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  for (;;) {
    const double u = 2.0 * uniform() - 1.0;
    const double v = 2.0 * uniform() - 1.0;
    const double s = u * u + v * v;
    if (s >= 1.0 || s == 0.0) continue;
    const double m = std::sqrt(-2.0 * det_log(s) / s);
    spare_ = v * m;
    have_spare_ = true;
    return u * m;
  }
}

Mat3 det_rot_z(double yaw) {
  const double c = det_cos(yaw), s = det_sin(yaw);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Mat3 det_exp(const Vec3& phi) {
  const double th2 = phi(0) * phi(0) + phi(1) * phi(1) + phi(2) * phi(2);
  Mat3 W;
  W << 0, -phi(2), phi(1), phi(2), 0, -phi(0), -phi(1), phi(0), 0;
  const Mat3 W2 = dm::mul(W, W);
  if (th2 < 1e-12) return Mat3::Identity() + W + 0.5 * W2;
  const double th = std::sqrt(th2);
  return Mat3::Identity() + (det_sin(th) / th) * W + ((1.0 - det_cos(th)) / th2) * W2;
}

Vec4 quat_wxyz(const Mat3& R) {
  // Shepperd's method: pivot on the largest of (w, x, y, z).
  const double tr = R(0, 0) + R(1, 1) + R(2, 2);
  double w, x, y, z;
  if (tr >= R(0, 0) && tr >= R(1, 1) && tr >= R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    w = 0.25 * s;
    x = (R(2, 1) - R(1, 2)) / s;
    y = (R(0, 2) - R(2, 0)) / s;
    z = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2));
    w = (R(2, 1) - R(1, 2)) / s;
    x = 0.25 * s;
    y = (R(0, 1) + R(1, 0)) / s;
    z = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) >= R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2));
    w = (R(0, 2) - R(2, 0)) / s;
    x = (R(0, 1) + R(1, 0)) / s;
    y = 0.25 * s;
    z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1));
    w = (R(1, 0) - R(0, 1)) / s;
    x = (R(0, 2) + R(2, 0)) / s;
    y = (R(1, 2) + R(2, 1)) / s;
    z = 0.25 * s;
  }
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  Vec4 q(w / n, x / n, y / n, z / n);
  if (q(0) < 0) q = -q;
  for (int k = 0; k < 4; ++k) q(k) = q(k) + 0.0;  // -0 -> +0 (prints as 0.000)
  return q;
}

}  // namespace objslam::sim::synth
