// The solver's own prior terms: (1) the analytic Jacobians of the pose and
// quadric linear priors and of the weak default prior against central
// differences (same retractions as test_factors: pose right perturbation by
// se3::retract, quadric by objslam::retract); (2) the online marginal priors
// against a dense Schur marginal of the same linearisation.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "objslam/core/solver/solver.hpp"
#include "core_test_util.hpp"

using namespace objslam;
using objslam::test::numeric_jacobian;
using objslam::test::rel_err;
using objslam::test::Rng;

namespace {

template <int R, int C>
Eigen::Matrix<double, R, C> random_matrix(Rng& rng, double a) {
  Eigen::Matrix<double, R, C> M;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) M(i, j) = rng.uni(-a, a);
  return M;
}

/// A rotation vector of random axis and angle in [0, max_angle] (kept below
/// pi so that Log is single-valued and JrInv finite).
Vec3 random_rotvec(Rng& rng, double max_angle) {
  Vec3 ax = rng.vec(-1, 1);
  while (ax.norm() < 1e-3) ax = rng.vec(-1, 1);
  return ax.normalized() * rng.uni(0.0, max_angle);
}

/// A random quadric tangent step: rotation up to `max_angle`, centroid +-2 m,
/// semi-axes +-0.4 m (the references' semi-axes are >= 0.5 m).
Vec9 random_quadric_step(Rng& rng, double max_angle) {
  Vec9 d;
  d.head<3>() = random_rotvec(rng, max_angle);
  d.segment<3>(3) = rng.vec(-2, 2);
  d.tail<3>() = rng.vec(-0.4, 0.4);
  return d;
}

// Tolerance of the Jacobian checks, as rel_err (max |J - N| / (1 + max |N|)).
// numeric_jacobian is Richardson-extrapolated central differences at
// h = 1e-6 (truncation O(h^4), negligible); its rounding error is about
// eps * |r| / h ~ 2e-16 * 1e2 / 1e-6 = 2e-8 for these residuals (|A| <= 4,
// |local| <= ~5, sigmas >= 0.1); measured (x86-64): <= 2.6e-9. 1e-6 leaves a
// margin of ~400 for aarch64's different rounding. Real Jacobian errors are
// far above it: the small-angle form (identity in place of JrInv and E.R) is
// off by 0.018-0.6 in rel_err at the rotations drawn here (> 0.3 rad), and
// each case checks that this wrong Jacobian would be caught
// (rel_err > 1e3 * kTol).
constexpr double kTol = 1e-6;
constexpr double kWrongCaught = 1e3 * kTol;

/// Checks a residual r(x), evaluated by eval(x, &r, &J) (J may be nullptr):
/// the same r without J, the analytic J against central differences along
/// `retract`, and, when `far` (rotation part > 0.3 rad), that the wrong
/// (small-angle) Jacobian wrong(J) would fail the same comparison.
template <int N, typename X, typename Eval, typename Retract, typename Wrong>
void check_jacobian(const X& x, Eval eval, Retract retract, bool far, Wrong wrong) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  VecN r, r2;
  MatN J;
  eval(x, &r, &J);
  eval(x, &r2, nullptr);
  REQUIRE(r == r2);
  const auto f = [&](const X& p) {
    VecN rr;
    eval(p, &rr, nullptr);
    return rr;
  };
  const MatN Nj = numeric_jacobian<N, N>(x, f, retract);
  REQUIRE(rel_err(J, Nj) < kTol);
  if (far) REQUIRE(rel_err(wrong(J), Nj) > kWrongCaught);
}

}  // namespace

TEST_CASE("pose linear prior: residual and Jacobian (right perturbation)", "[solver][priors][jacobian]") {
  Rng rng(41);
  int far = 0;
  for (int i = 0; i < 200; ++i) {
    const Pose ref{rng.rot(), rng.vec(-3, 3)};
    Vec6 d;
    d << rng.vec(-2, 2), random_rotvec(rng, i % 2 ? 0.05 : 2.5);
    const Pose T = se3::retract(ref, d);
    const Mat6 A = random_matrix<6, 6>(rng, 4.0);
    const Vec6 b = random_matrix<6, 1>(rng, 1.0);
    const auto eval = [&](const Pose& p, Vec6* r, Mat6* J) { eval_pose_linear_prior(p, ref, A, b, r, J); };
    INFO("case " << i);
    // r = A local(ref, T) + b, local = (E.t, Log(E.R)), E = ref^-1 T.
    Vec6 r;
    eval(T, &r, nullptr);
    REQUIRE((r - (A * se3::local(ref, T) + b)).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + r.cwiseAbs().maxCoeff()));
    const bool is_far = d.tail<3>().norm() > 0.3;
    far += is_far;
    // Wrong: the Jacobian at the reference (J = A, no E.R, no JrInv).
    check_jacobian<6>(T, eval, &se3::retract, is_far, [&](const Mat6&) { return A; });
  }
  REQUIRE(far > 60);
  // At the reference the chart is the tangent: J = A.
  const Pose ref{rng.rot(), rng.vec(-1, 1)};
  const Mat6 A = random_matrix<6, 6>(rng, 2.0);
  Vec6 r;
  Mat6 J;
  eval_pose_linear_prior(ref, ref, A, Vec6::Zero(), &r, &J);
  REQUIRE(r.cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE((J - A).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("quadric linear prior: residual and Jacobian (quadric retract)", "[solver][priors][jacobian]") {
  Rng rng(42);
  int far = 0;
  for (int i = 0; i < 200; ++i) {
    const Quadric ref{rng.rot(), rng.vec(-3, 3), rng.vec(0.5, 2.0)};
    const Vec9 d = random_quadric_step(rng, i % 2 ? 0.05 : 2.5);
    const Quadric q = retract(ref, d);
    const Mat9 A = random_matrix<9, 9>(rng, 4.0);
    const Vec9 b = random_matrix<9, 1>(rng, 1.0);
    const auto eval = [&](const Quadric& p, Vec9* r, Mat9* J) { eval_quadric_linear_prior(p, ref, A, b, r, J); };
    INFO("case " << i);
    REQUIRE((quadric_local(ref, q) - d).cwiseAbs().maxCoeff() < 1e-9);  // the chart inverts retract
    Vec9 r;
    eval(q, &r, nullptr);
    REQUIRE((r - (A * quadric_local(ref, q) + b)).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + r.cwiseAbs().maxCoeff()));
    const bool is_far = d.head<3>().norm() > 0.3;
    far += is_far;
    check_jacobian<9>(q, eval, &objslam::retract, is_far, [&](const Mat9&) { return A; });
  }
  REQUIRE(far > 60);
}

TEST_CASE("weak default prior: residual, zero rows of enabled blocks, Jacobian", "[solver][priors][jacobian]") {
  Rng rng(43);
  int far = 0;
  for (int i = 0; i < 240; ++i) {
    const int enabled = i % 8;  // bit 0 size, bit 1 orientation, bit 2 centroid
    LandmarkPriors pr;
    pr.use_size = (enabled & 1) != 0;
    pr.use_orientation = (enabled & 2) != 0;
    pr.use_centroid = (enabled & 4) != 0;
    SolverParams sp;
    sp.weak_sigma_rot = rng.uni(0.1, 3.0);
    sp.weak_sigma_trans = rng.uni(0.1, 3.0);
    sp.weak_sigma_size = rng.uni(0.1, 3.0);
    const Quadric initial{rng.rot(), rng.vec(-3, 3), rng.vec(0.5, 2.0)};
    const Vec9 d = random_quadric_step(rng, (i / 8) % 2 ? 0.05 : 2.5);
    const Quadric q = retract(initial, d);
    const auto eval = [&](const Quadric& p, Vec9* r, Mat9* J) { eval_weak_prior(p, initial, pr, sp, r, J); };
    INFO("case " << i << " enabled " << enabled);
    Vec9 r;
    Mat9 J;
    eval(q, &r, &J);
    const Vec9 loc = quadric_local(initial, q);
    const bool off[3] = {!pr.use_orientation, !pr.use_centroid, !pr.use_size};
    const double sig[3] = {sp.weak_sigma_rot, sp.weak_sigma_trans, sp.weak_sigma_size};
    for (int blk = 0; blk < 3; ++blk) {
      const Vec3 expect = off[blk] ? Vec3(loc.segment<3>(3 * blk) / sig[blk]) : Vec3::Zero();
      REQUIRE((r.segment<3>(3 * blk) - expect).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + expect.cwiseAbs().maxCoeff()));
      if (!off[blk]) REQUIRE(J.middleRows<3>(3 * blk).isZero(0.0));
    }
    const bool is_far = !pr.use_orientation && d.head<3>().norm() > 0.3;
    far += is_far;
    check_jacobian<9>(q, eval, &objslam::retract, is_far, [&](Mat9 wrong) {
      wrong.block<3, 3>(0, 0) = Mat3::Identity() / sp.weak_sigma_rot;  // small-angle rotation block
      return wrong;
    });
  }
  REQUIRE(far > 30);
}

// ---------------------------------------------------------------------------
// Marginal priors against a dense Schur marginal
// ---------------------------------------------------------------------------
namespace {

/// T_w_c at centre c looking at `target` (camera z forward, y down, world z up).
Pose look_at(const Vec3& c, const Vec3& target) {
  const Vec3 z = (target - c).normalized();
  const Vec3 x = z.cross(Vec3::UnitZ()).normalized();
  Pose T;
  T.R.col(0) = x;
  T.R.col(1) = z.cross(x);
  T.R.col(2) = z;
  T.t = c;
  return T;
}

bool find_landmark_view(const Solver& s, std::uint32_t id, LandmarkView* out) {
  for (int i = 0; i < Solver::landmark_slots(); ++i)
    if (s.landmark_view(i, out) && out->id == id) return true;
  return false;
}

/// Expected marginal priors after the solver marginalises its oldest window
/// keyframe x0, computed densely from the current state (public views only):
/// every term touching x0 (its pose prior, the odometry x0 -> x1, its boxes)
/// is linearised by central differences of the public eval_* residuals into one
/// Jacobian over (x0, x1, l_1..l_n); H = J^T J, g = J^T r; x0 is eliminated by
/// the dense Schur complement; the diagonal blocks of x1 and of each l_j are
/// the expected priors (docs/SOLVER.md: block-diagonal approximation).
/// Charts: x1 in its tangent (right perturbation) at its current pose, which
/// is the chart of the new prior (reference = current x1, local(ref, .) has
/// Jacobian I there). Landmark j in the chart of its marginal prior: c with
/// q = retract(ref_j, c), ref_j = the prior's reference if it has one (c* =
/// quadric_local(ref_j, q) != 0), else its current value (c* = 0); its earlier
/// prior r = A c + b is exact in that chart and is added. The gradient is
/// reported at the chart origin (g(0) = g(c*) - H c*), as A^T b is.
struct DenseMarginal {
  std::int64_t x1_id = -1;
  Pose x1_ref;
  Mat6 H_x1 = Mat6::Zero(), H_x1_no_schur = Mat6::Zero();
  Vec6 g_x1 = Vec6::Zero();
  double resid_scale = 0;  ///< sqrt(|r|^2 + ...): gradient entries are <= sqrt(H_ii) * this
  int coupled = 0;         ///< boxes of x0 that act on its pose
  std::vector<std::uint32_t> lm_id;
  std::vector<Quadric> lm_ref;
  std::vector<bool> lm_had_prior;  ///< a marginal prior before this marginalisation
  std::vector<Mat9> H_lm, H_lm_untransported;
  std::vector<Vec9> g_lm;
};

/// SolverParams::fixed_observations: x0's boxes stay in the problem as
/// fixed-pose factors of their landmarks (no part in the marginalisation),
/// and each landmark's oldest fixed factor, from keyframe `kf` at that
/// keyframe's final pose, is folded into its marginal prior when its ring is
/// full (kf < 0: not full yet, no landmark prior changes).
struct Fold {
  bool on = false;
  std::int64_t kf = -1;
  const std::vector<std::vector<Box>>* boxes = nullptr;  ///< [keyframe][landmark id - 10], all sides used
  const std::vector<std::vector<double>>* weights = nullptr;  ///< their correlation weights, same indexing
};

DenseMarginal dense_marginal(const Solver& s, const Fold& fold) {
  // Step of the central differences (Richardson, truncation O(h^4)): 1e-4
  // (rad, m) rather than 1e-6, since the rounding error eps |r| / h then
  // stays ~1e-11 even in the weakly observed columns of a box Jacobian.
  constexpr double kStep = 1e-4;
  DenseMarginal out;
  KeyframeView k0, k1;
  REQUIRE(s.window_keyframe(0, &k0));
  REQUIRE(s.window_keyframe(1, &k1));
  REQUIRE(k1.has_odom);
  out.x1_id = k1.id;
  out.x1_ref = k1.T;
  const int n = fold.on && fold.kf < 0 ? 0 : k0.num_obs;
  std::vector<ObservationView> ov(static_cast<std::size_t>(n));
  std::vector<LandmarkView> lv(static_cast<std::size_t>(n));
  std::vector<Vec9> c_star(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    REQUIRE(s.window_observation(0, j, &ov[j]));
    REQUIRE(find_landmark_view(s, ov[j].landmark, &lv[j]));
    out.lm_id.push_back(lv[j].id);
    out.lm_ref.push_back(lv[j].has_marginal ? lv[j].marginal_ref : lv[j].q);
    out.lm_had_prior.push_back(lv[j].has_marginal);
    c_star[j] = quadric_local(out.lm_ref[j], lv[j].q);
  }
  const int dim = 12 + 9 * n;
  const int rows = (k0.has_prior ? 6 : 0) + 6 + 4 * n;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, dim);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(rows);
  const auto add_vec9 = [](const Vec9& c, const Vec9& d) { return Vec9(c + d); };
  int row = 0;
  if (k0.has_prior) {
    const auto f = [&](const Pose& P) {
      Vec6 rr;
      eval_pose_linear_prior(P, k0.prior_ref, k0.prior_A, k0.prior_b, &rr, nullptr);
      return rr;
    };
    r.segment<6>(row) = f(k0.T);
    J.block<6, 6>(row, 0) = numeric_jacobian<6, 6>(k0.T, f, &se3::retract, kStep);
    row += 6;
  }
  {
    const auto f = [&](const Pose& Pi, const Pose& Pj) {
      OdometryEval e;
      REQUIRE(eval_odometry(Pi, Pj, k1.odom, k1.odom_sqrt_info, &e) == Status::kOk);
      return e.r;
    };
    r.segment<6>(row) = f(k0.T, k1.T);
    J.block<6, 6>(row, 0) = numeric_jacobian<6, 6>(k0.T, [&](const Pose& P) { return f(P, k1.T); }, &se3::retract, kStep);
    J.block<6, 6>(row, 6) = numeric_jacobian<6, 6>(k1.T, [&](const Pose& P) { return f(k0.T, P); }, &se3::retract, kStep);
    row += 6;
  }
  for (int j = 0; j < n; ++j) {
    const Quadric& ref = out.lm_ref[j];
    // The box term: x0's box, or (fold) the folded fixed factor: its
    // keyframe's box at that keyframe's final pose, acting on the landmark only.
    Pose Pb = k0.T;
    Box z = ov[j].box;
    BoxMask mask = ov[j].mask;
    double w = ov[j].weight;
    if (fold.on) {
      REQUIRE(s.pose(fold.kf, &Pb));
      z = (*fold.boxes)[static_cast<std::size_t>(fold.kf)][lv[j].id - 10];
      w = (*fold.weights)[static_cast<std::size_t>(fold.kf)][lv[j].id - 10];
      mask = BoxMask{};
    }
    const auto f = [&](const Pose& P, const Vec9& c) {
      BoxEval e;
      REQUIRE(eval_box(P, retract(ref, c), s.intrinsics(), z, mask, s.factor_params(), &e, w) == Status::kOk);
      return e.r;
    };
    r.segment<4>(row) = f(Pb, c_star[j]);
    // A box acts on its pose only when its landmark is mature and the box is
    // inside the chi^2 gate (docs/SOLVER.md); otherwise the landmark is
    // conditioned on the held pose: no pose columns, no Schur term.
    BoxEval e0;
    REQUIRE(eval_box(Pb, lv[j].q, s.intrinsics(), z, mask, s.factor_params(), &e0, w) == Status::kOk);
    const bool couples = !fold.on && s.params().objects_act_on_poses && s.landmark_mature(lv[j].id) &&
                         e0.chi2 <= s.factor_params().box_pose_gate_chi2;
    out.coupled += couples;
    if (couples)
      J.block<4, 6>(row, 0) = numeric_jacobian<4, 6>(k0.T, [&](const Pose& P) { return f(P, c_star[j]); }, &se3::retract, kStep);
    J.block<4, 9>(row, 12 + 9 * j) =
        numeric_jacobian<4, 9>(c_star[j], [&](const Vec9& c) { return f(Pb, c); }, add_vec9, kStep);
    row += 4;
  }
  REQUIRE(row == rows);
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd g = J.transpose() * r;
  // Dense Schur complement of x0 (columns 0..5).
  const int m = dim - 6;
  const Eigen::MatrixXd Hoo = H.topLeftCorner(6, 6), Hor = H.topRightCorner(6, m), Hrr = H.bottomRightCorner(m, m);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hoo);
  REQUIRE(ldlt.info() == Eigen::Success);
  const Eigen::MatrixXd Hm = Hrr - Hor.transpose() * ldlt.solve(Hor);
  const Eigen::VectorXd gm = g.tail(m) - Hor.transpose() * ldlt.solve(g.head(6));
  out.H_x1 = Hm.topLeftCorner(6, 6);
  out.H_x1_no_schur = Hrr.topLeftCorner(6, 6);
  out.g_x1 = gm.head(6);
  double rs2 = r.squaredNorm();
  for (int j = 0; j < n; ++j) {
    Mat9 Hj = Hm.block<9, 9>(6 + 9 * j, 6 + 9 * j);
    Vec9 gj = gm.segment<9>(6 + 9 * j) - Hj * c_star[j];
    // The same new term without the chart transport (as if it were in the
    // chart at the current value): only for the sensitivity check.
    Mat9 Hu = Hj;
    if (lv[j].has_marginal) {
      const Mat9 Hp = lv[j].marginal_A.transpose() * lv[j].marginal_A;
      Mat9 M = Mat9::Identity();  // d c / d (tangent at q) = diag(JrInv(c*_theta), I, I)
      M.topLeftCorner<3, 3>() = so3::JrInv(c_star[j].head<3>());
      Hu = M.transpose() * Hj * M + Hp;
      Hj += Hp;
      gj += lv[j].marginal_A.transpose() * lv[j].marginal_b;
      rs2 += lv[j].marginal_b.squaredNorm() + c_star[j].dot(Hj * c_star[j]);
    }
    out.H_lm.push_back(Hj);
    out.H_lm_untransported.push_back(Hu);
    out.g_lm.push_back(gj);
  }
  out.resid_scale = std::sqrt(rs2);
  return out;
}

/// Largest |X_ij - H_ij| / sqrt(H_ii H_jj): the difference of two
/// information matrices in units of the expected one's own scale per
/// variable (|H_ij| <= sqrt(H_ii H_jj) for a PSD H), so that radians, metres
/// and weakly observed directions all count alike.
template <int N>
double info_err(const Eigen::Matrix<double, N, N>& X, const Eigen::Matrix<double, N, N>& H) {
  double e = 0;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) e = std::fmax(e, std::fabs(X(i, j) - H(i, j)) / std::sqrt(H(i, i) * H(j, j)));
  return e;
}
/// Largest |x_i - g_i| / (sqrt(H_ii) * scale): gradient entries are bounded by
/// sqrt(H_ii) times the norm of the residuals they come from.
template <int N>
double grad_err(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, 1>& g,
                const Eigen::Matrix<double, N, N>& H, double scale) {
  double e = 0;
  for (int i = 0; i < N; ++i) e = std::fmax(e, std::fabs(x(i) - g(i)) / (std::sqrt(H(i, i)) * scale));
  return e;
}

}  // namespace

TEST_CASE("marginal priors equal the diagonal blocks of the dense Schur marginal", "[solver][marginal]") {
  // Tolerance of the comparisons (info_err / grad_err, dimensionless, in
  // units of the expected information's own scale): the dense reference uses
  // central differences at h = 1e-4 (rounding ~1e-11 relative per column,
  // truncation O(h^4)), H = J^T J doubles that, the 6x6 Schur solve on the
  // gauge-stiff x0 (information 1e8) adds cond * eps ~ 1e-8 at most, and the
  // eigen-floor (1e-12 * max) drops only round-off. Measured (x86-64 and
  // aarch64 under qemu): info_err <= 3e-9, grad_err <= 1e-9, so 1e-6 leaves a
  // margin of ~300. What a wrong marginal would give here, each checked below to stay
  // caught (> 1e2 * kInfoTol): no Schur correction of the x1 prior 0.96-1.1
  // (later marginalisations; the first, behind the stiff gauge, 3e-5, still
  // above kInfoTol), no Jr transport of a landmark's later terms 0.03-0.6, a
  // zero offset (b = 0) 0.09-0.65 (coupled modes).
  constexpr double kInfoTol = 1e-6;
  const Intrinsics K{525, 525, 320, 240, 640, 480};  // fx fy cx cy width height
  // Modes: 0 every box coupled to its pose; 1 every box held off it
  // (immature landmarks); 2 coupled, with fixed_observations = 1 (x0's boxes
  // stay as fixed-pose factors, the previous one is folded in).
  const char* const mode_name[3] = {"boxes coupled", "boxes held", "fixed observations, folded"};
  for (const int mode : {0, 1, 2}) {
    const bool coupled = mode != 1, fixed = mode == 2;
    FactorParams fp;
    // Plain least squares, so that the dense reference (central differences
    // of eval_box's residual) is exactly the Gauss-Newton linearisation the
    // solver marginalises (with a robust kernel the solver uses IRLS-weighted
    // Jacobians, the weight held fixed). `coupled`: every box acts on its pose
    // (mature from the first view, no gate); else every landmark is immature
    // and its boxes leave x0 without a Schur term.
    fp.box_kernel = RobustKernel::kNone;
    SolverParams sp;
    sp.window_keyframes = 3;
    sp.fixed_observations = fixed ? 1 : 0;  // 0: every leaving box into the marginal priors
    if (coupled) {
      fp.box_pose_gate_chi2 = 1e300;
      sp.mature_min_observations = 0;
      sp.mature_min_parallax_deg = 0;
    }  // else the defaults: 5 views are immature (10 needed), every box held off its pose
    auto s = std::make_unique<Solver>();
    REQUIRE(s->init(Solver::Mode::kOnline, sp, fp, K) == Status::kOk);

    Rng rng(44);
    const Vec3 target(0, 4, 1);
    const int frames = 6;  // 3 marginalisations
    std::vector<Pose> truth;
    for (int k = 0; k < frames; ++k)
      truth.push_back(look_at(Vec3(-1.0 + 0.4 * k, 0.05 * k, 1.4), target + rng.vec(-0.1, 0.1)));
    std::vector<std::vector<Box>> boxes(frames, std::vector<Box>(3, Box::Zero()));
    std::vector<std::vector<double>> weights(frames, std::vector<double>(3, 1.0));
    std::vector<Quadric> quads(3);
    const Vec3 centres[3] = {Vec3(-0.6, 3.8, 0.9), Vec3(0.5, 4.3, 1.1), Vec3(0.0, 3.5, 0.7)};
    for (int i = 0; i < 3; ++i) {
      quads[i].R = so3::Exp(Vec3(0, 0, rng.uni(-M_PI, M_PI)));
      quads[i].t = centres[i];
      quads[i].s = rng.vec(0.2, 0.4);
    }
    const Mat6 W = Mat6::Identity() * 50.0;

    int marginalized = 0;
    for (int k = 0; k < frames; ++k) {
      Pose u = k > 0 ? truth[k - 1].inverse() * truth[k] : Pose{};
      Vec6 noise;
      noise << rng.vec(-0.02, 0.02), rng.vec(-0.01, 0.01);
      u = se3::retract(u, noise);
      const bool marginalizes = s->window_size() == sp.window_keyframes;
      DenseMarginal dm;
      Fold fold;
      if (marginalizes) {
        KeyframeView x0;
        REQUIRE(s->window_keyframe(0, &x0));
        fold.on = fixed;
        fold.kf = x0.id - sp.fixed_observations;  // every landmark is seen from every keyframe
        fold.boxes = &boxes;
        fold.weights = &weights;
        dm = dense_marginal(*s, fold);
      }
      const Pose init = k == 0 ? truth[0] : s->latest_pose() * u;
      REQUIRE(s->add_keyframe(1000 * k, init, u, W) == k);
      if (marginalizes) {
        ++marginalized;
        INFO("marginalisation " << marginalized << ", " << mode_name[mode]);
        KeyframeView x1;
        REQUIRE(s->window_keyframe(0, &x1));
        REQUIRE(x1.id == dm.x1_id);
        REQUIRE(x1.has_prior);
        REQUIRE_FALSE(x1.has_odom);
        REQUIRE((x1.prior_ref.R == dm.x1_ref.R && x1.prior_ref.t == dm.x1_ref.t));  // at the current x1
        const Mat6 Hs = x1.prior_A.transpose() * x1.prior_A;
        const Vec6 gs = x1.prior_A.transpose() * x1.prior_b;
        const double e_H = info_err<6>(Hs, dm.H_x1), e_g = grad_err<6>(gs, dm.g_x1, dm.H_x1, dm.resid_scale);
        INFO("pose prior: info_err " << e_H << " grad_err " << e_g << " (without the Schur term: "
                                     << info_err<6>(dm.H_x1_no_schur, dm.H_x1) << ")");
        CHECK(e_H < kInfoTol);
        CHECK(e_g < kInfoTol);
        // The comparison resolves the Schur correction (x0's information
        // passed on through the odometry) on the second marginalisation, where
        // x0's prior is no longer the stiff gauge.
        if (marginalized >= 2) CHECK(info_err<6>(dm.H_x1_no_schur, dm.H_x1) > 1e2 * kInfoTol);
        // The stored offset matters: g != 0 is observable (with the boxes held
        // off the poses, gauge and odometry are met exactly and g = 0).
        if (coupled) CHECK(grad_err<6>(Vec6::Zero(), dm.g_x1, dm.H_x1, dm.resid_scale) > 1e2 * kInfoTol);
        REQUIRE(dm.lm_id.size() == (fixed && fold.kf < 0 ? 0u : 3u));
        REQUIRE(dm.coupled == (mode == 0 ? 3 : 0));
        for (int a = 0; a < Solver::landmark_slots(); ++a) {
          LandmarkView v;
          if (!s->landmark_view(a, &v)) continue;
          REQUIRE(v.fixed_obs == sp.fixed_observations);
          if (fixed && fold.kf < 0) REQUIRE_FALSE(v.has_marginal);  // nothing folded yet
        }
        for (std::size_t j = 0; j < dm.lm_id.size(); ++j) {
          LandmarkView v;
          REQUIRE(find_landmark_view(*s, dm.lm_id[j], &v));
          INFO("landmark " << v.id);
          REQUIRE(v.has_marginal);
          // The prior keeps the chart of its first marginalisation point.
          REQUIRE((v.marginal_ref.R == dm.lm_ref[j].R && v.marginal_ref.t == dm.lm_ref[j].t && v.marginal_ref.s == dm.lm_ref[j].s));
          const Mat9 Hl = v.marginal_A.transpose() * v.marginal_A;
          const Vec9 gl = v.marginal_A.transpose() * v.marginal_b;
          const double eh = info_err<9>(Hl, dm.H_lm[j]), eg = grad_err<9>(gl, dm.g_lm[j], dm.H_lm[j], dm.resid_scale);
          INFO("landmark prior: info_err " << eh << " grad_err " << eg << " (untransported "
                                           << info_err<9>(dm.H_lm_untransported[j], dm.H_lm[j]) << ")");
          CHECK(eh < kInfoTol);
          CHECK(eg < kInfoTol);
          if (dm.lm_had_prior[j]) CHECK(info_err<9>(dm.H_lm_untransported[j], dm.H_lm[j]) > 1e2 * kInfoTol);
        }
      }
      for (int i = 0; i < 3; ++i) {
        if (k == 0) {
          Quadric q0 = quads[i];
          q0.t += rng.vec(-0.15, 0.15);
          q0.R = q0.R * so3::Exp(rng.vec(-0.1, 0.1));
          q0.s = q0.s.cwiseProduct(Vec3::Ones() + rng.vec(-0.15, 0.15));
          REQUIRE(s->add_landmark(10 + i, q0, LandmarkPriors{}) == Status::kOk);
        }
        Box b;
        REQUIRE(predict_box(truth[k], quads[i], K, &b) == Status::kOk);
        REQUIRE(b(0) > 20);
        REQUIRE(b(1) > 20);
        REQUIRE(b(2) < K.width - 20);
        REQUIRE(b(3) < K.height - 20);
        const double d3 = rng.uni(-2, 2), d2 = rng.uni(-2, 2), d1 = rng.uni(-2, 2), d0 = rng.uni(-2, 2);  // x86-64's order
        b += Vec4(d0, d1, d2, d3);
        boxes[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = b;
        REQUIRE(s->add_observation(k, 10 + i, b, BoxMask{}) == Status::kOk);
        REQUIRE(s->observation_weight(k, 10 + i, &weights[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)]));
      }
      REQUIRE(s->optimize().status == Status::kOk);
    }
    REQUIRE(marginalized == frames - sp.window_keyframes);
  }
}
