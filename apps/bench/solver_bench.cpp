// objslam-bench-solver: per-frame timing, allocation count and memory of the
// online solver on a generated office scene, and the same window problems
// solved by Ceres (when built with it). Not a test: prints numbers.
//
//   objslam-bench-solver [--frames N] [--objects N] [--detections N]
//                        [--ceres-every K] [--seed S]
#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/core/solver/solver.hpp"
#include "objslam/solverbench/alloc_hook.hpp"
#include "objslam/solverbench/solver_scene.hpp"

#ifdef OBJSLAM_HAVE_CERES
#include <ceres/ceres.h>
#endif

using namespace objslam;

namespace {

double cpu_ms() { return bench::thread_cpu_ms(); }

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

#ifdef OBJSLAM_HAVE_CERES
// Ambient layouts: pose = [R (9, column-major), t (3)], quadric = [R (9), t (3), s (3)].
void pack(const Pose& T, double* x) {
  std::memcpy(x, T.R.data(), 9 * sizeof(double));
  std::memcpy(x + 9, T.t.data(), 3 * sizeof(double));
}
Pose unpack_pose(const double* x) {
  Pose T;
  std::memcpy(T.R.data(), x, 9 * sizeof(double));
  std::memcpy(T.t.data(), x + 9, 3 * sizeof(double));
  return T;
}
void pack(const Quadric& q, double* x) {
  std::memcpy(x, q.R.data(), 9 * sizeof(double));
  std::memcpy(x + 9, q.t.data(), 3 * sizeof(double));
  std::memcpy(x + 12, q.s.data(), 3 * sizeof(double));
}
Quadric unpack_quadric(const double* x) {
  Quadric q;
  std::memcpy(q.R.data(), x, 9 * sizeof(double));
  std::memcpy(q.t.data(), x + 9, 3 * sizeof(double));
  std::memcpy(q.s.data(), x + 12, 3 * sizeof(double));
  return q;
}

// Manifolds whose PlusJacobian is [I; 0]: cost functions then write their
// tangent Jacobian into the first tangent-size ambient columns.
class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 12; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* d, double* y) const override {
    pack(se3::retract(unpack_pose(x), Eigen::Map<const Vec6>(d)), y);
    return true;
  }
  bool PlusJacobian(const double*, double* J) const override {
    Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>> M(J);
    M.setZero();
    M.topRows<6>().setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* d) const override {
    Eigen::Map<Vec6>{d} = se3::local(unpack_pose(x), unpack_pose(y));
    return true;
  }
  bool MinusJacobian(const double*, double* J) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 12, Eigen::RowMajor>> M(J);
    M.setZero();
    M.leftCols<6>().setIdentity();
    return true;
  }
};
class QuadricManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 15; }
  int TangentSize() const override { return 9; }
  bool Plus(const double* x, const double* d, double* y) const override {
    pack(retract(unpack_quadric(x), Eigen::Map<const Vec9>(d)), y);
    return true;
  }
  bool PlusJacobian(const double*, double* J) const override {
    Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> M(J);
    M.setZero();
    M.topRows<9>().setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* d) const override {
    Eigen::Map<Vec9>{d} = quadric_local(unpack_quadric(x), unpack_quadric(y));
    return true;
  }
  bool MinusJacobian(const double*, double* J) const override {
    Eigen::Map<Eigen::Matrix<double, 9, 15, Eigen::RowMajor>> M(J);
    M.setZero();
    M.leftCols<9>().setIdentity();
    return true;
  }
};

template <int R>
void put_jac(double** jac, int block, int ambient, const Eigen::Matrix<double, R, Eigen::Dynamic>& Jt) {
  if (!jac || !jac[block]) return;
  Eigen::Map<Eigen::Matrix<double, R, Eigen::Dynamic, Eigen::RowMajor>> M(jac[block], R, ambient);
  M.setZero();
  M.leftCols(Jt.cols()) = Jt;
}

// Invalid projection: zero residual and Jacobian (the term is dropped, as in
// the objslam solver).
class BoxCost : public ceres::SizedCostFunction<4, 12, 15> {
 public:
  BoxCost(const Solver* s, const ObservationView& o) : s_(s), o_(o) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    BoxEval e;
    const Status st = eval_box(unpack_pose(p[0]), unpack_quadric(p[1]), s_->intrinsics(), o_.box, o_.mask,
                               s_->factor_params(), &e, o_.weight);
    if (st != Status::kOk) e = BoxEval{};
    Eigen::Map<Vec4>{r} = e.r;
    put_jac<4>(jac, 0, 12, e.J_x);
    put_jac<4>(jac, 1, 15, e.J_q);
    return true;
  }

 private:
  const Solver* s_;
  ObservationView o_;
};
class OdomCost : public ceres::SizedCostFunction<6, 12, 12> {
 public:
  OdomCost(const Pose& u, const Mat6& W) : u_(u), W_(W) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    OdometryEval e;
    if (eval_odometry(unpack_pose(p[0]), unpack_pose(p[1]), u_, W_, &e) != Status::kOk) return false;
    Eigen::Map<Vec6>{r} = e.r;
    put_jac<6>(jac, 0, 12, e.J_i);
    put_jac<6>(jac, 1, 12, e.J_j);
    return true;
  }

 private:
  Pose u_;
  Mat6 W_;
};
class PosePriorCost : public ceres::SizedCostFunction<6, 12> {
 public:
  PosePriorCost(const Pose& ref, const Mat6& A, const Vec6& b) : ref_(ref), A_(A), b_(b) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    Vec6 rr;
    Mat6 J;
    eval_pose_linear_prior(unpack_pose(p[0]), ref_, A_, b_, &rr, &J);
    Eigen::Map<Vec6>{r} = rr;
    put_jac<6>(jac, 0, 12, J);
    return true;
  }

 private:
  Pose ref_;
  Mat6 A_;
  Vec6 b_;
};
// Landmark priors: kind 0 size, 1 orientation, 2 centroid.
class Prior3Cost : public ceres::SizedCostFunction<3, 15> {
 public:
  Prior3Cost(int kind, const LandmarkPriors& p) : kind_(kind), p_(p) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    Prior3Eval e;
    const Quadric q = unpack_quadric(p[0]);
    Status st = Status::kOk;
    if (kind_ == 0) st = eval_size_prior(q, p_.s_hat_sorted, p_.size_sigma, &e, p_.size_up_axis);
    if (kind_ == 1) st = eval_orientation_prior(q, p_.R_alpha, p_.rot_sigma, &e);
    if (kind_ == 2) st = eval_centroid_prior(q, p_.t_alpha, p_.centroid_sigma, &e);
    if (st != Status::kOk) e = Prior3Eval{};
    Eigen::Map<Vec3>{r} = e.r;
    put_jac<3>(jac, 0, 15, e.J_q);
    return true;
  }

 private:
  int kind_;
  LandmarkPriors p_;
};
// kind 0: weak default prior, 1: marginal prior.
class Prior9Cost : public ceres::SizedCostFunction<9, 15> {
 public:
  Prior9Cost(int kind, const LandmarkView& v, const SolverParams& sp) : kind_(kind), v_(v), sp_(sp) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    Vec9 rr;
    Mat9 J;
    const Quadric q = unpack_quadric(p[0]);
    if (kind_ == 0) eval_weak_prior(q, v_.initial, v_.priors, sp_, &rr, &J);
    else eval_quadric_linear_prior(q, v_.marginal_ref, v_.marginal_A, v_.marginal_b, &rr, &J);
    Eigen::Map<Vec9>{r} = rr;
    put_jac<9>(jac, 0, 15, J);
    return true;
  }

 private:
  int kind_;
  LandmarkView v_;
  SolverParams sp_;
};

struct CeresResult {
  double time_ms = 0;
  double cost = 0;  // objslam objective (window_cost) at Ceres' final state
  int iterations = 0;
};

/// One window problem as Ceres holds it: built from the solver's state, solved later (the
/// bench solves it before or after our optimize(), see bench_frame).
struct CeresWindow {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<std::array<double, 12>> P;
  std::vector<std::array<double, 15>> Q;
  std::vector<bool> active;
  std::vector<Quadric> q0;  ///< every slot's quadric at build time (inactive ones stay)
  ceres::Solver::Options opt;
};

std::unique_ptr<CeresWindow> build_ceres(const Solver& s, int max_iterations, ceres::LinearSolverType linear_solver) {
  auto w = std::make_unique<CeresWindow>();
  const int np = s.window_size();
  w->P.resize(np);
  w->Q.resize(Solver::landmark_slots());
  w->active.assign(Solver::landmark_slots(), false);
  w->q0.resize(Solver::landmark_slots());
  auto& P = w->P;
  auto& Q = w->Q;
  auto& active = w->active;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  w->problem = std::make_unique<ceres::Problem>(po);
  ceres::Problem& problem = *w->problem;
  static PoseManifold pm;
  static QuadricManifold qm;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (int a = 0; a < Solver::landmark_slots(); ++a) {
    LandmarkView v;
    if (!s.landmark_view(a, &v)) continue;
    w->q0[a] = v.q;
    if (v.window_obs <= 0) continue;
    active[a] = true;
    pack(v.q, Q[a].data());
    problem.AddParameterBlock(Q[a].data(), 15, &qm);
    ordering->AddElementToGroup(Q[a].data(), 0);
    if (v.priors.use_size) problem.AddResidualBlock(new Prior3Cost(0, v.priors), nullptr, Q[a].data());
    if (v.priors.use_orientation) problem.AddResidualBlock(new Prior3Cost(1, v.priors), nullptr, Q[a].data());
    if (v.priors.use_centroid) problem.AddResidualBlock(new Prior3Cost(2, v.priors), nullptr, Q[a].data());
    if (!(v.priors.use_size && v.priors.use_orientation && v.priors.use_centroid))
      problem.AddResidualBlock(new Prior9Cost(0, v, s.params()), nullptr, Q[a].data());
    if (v.has_marginal) problem.AddResidualBlock(new Prior9Cost(1, v, s.params()), nullptr, Q[a].data());
  }
  for (int k = 0; k < np; ++k) {
    KeyframeView kv;
    s.window_keyframe(k, &kv);
    pack(kv.T, P[k].data());
    problem.AddParameterBlock(P[k].data(), 12, &pm);
    ordering->AddElementToGroup(P[k].data(), 1);
    if (kv.has_prior) problem.AddResidualBlock(new PosePriorCost(kv.prior_ref, kv.prior_A, kv.prior_b), nullptr, P[k].data());
    if (kv.has_odom) problem.AddResidualBlock(new OdomCost(kv.odom, kv.odom_sqrt_info), nullptr, P[k - 1].data(), P[k].data());
    for (int j = 0; j < kv.num_obs; ++j) {
      ObservationView ov;
      s.window_observation(k, j, &ov);
      int slot = -1;
      for (int a = 0; a < Solver::landmark_slots() && slot < 0; ++a) {
        LandmarkView v;
        if (active[a] && s.landmark_view(a, &v) && v.id == ov.landmark) slot = a;
      }
      problem.AddResidualBlock(new BoxCost(&s, ov), nullptr, P[k].data(), Q[slot].data());
    }
  }
  ceres::Solver::Options& opt = w->opt;
  opt.linear_solver_type = linear_solver;
  opt.linear_solver_ordering.reset(ordering);
  opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opt.max_num_iterations = max_iterations;
  opt.function_tolerance = s.params().relative_cost_tol;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  return w;
}

/// Solves a built window (timed: Solve() only) and scores its final state with our objective.
CeresResult solve_ceres(CeresWindow& w, const Solver& s) {
  ceres::Solver::Summary sum;
  const double t0 = cpu_ms();
  ceres::Solve(w.opt, w.problem.get(), &sum);
  CeresResult res;
  res.time_ms = cpu_ms() - t0;
  res.iterations = static_cast<int>(sum.iterations.size()) - 1;
  const int np = static_cast<int>(w.P.size());
  std::vector<Pose> poses(np);
  std::vector<Quadric> quads(Solver::landmark_slots());
  for (int k = 0; k < np; ++k) poses[k] = unpack_pose(w.P[k].data());
  for (int a = 0; a < Solver::landmark_slots(); ++a) quads[a] = w.active[a] ? unpack_quadric(w.Q[a].data()) : w.q0[a];
  res.cost = s.window_cost(poses.data(), quads.data());
  return res;
}
#endif

/// The command line: frames, scene settings, how often Ceres solves the same window.
struct BenchArgs {
  int frames = 20000, ceres_every = 100;
  solverbench::SceneConfig cfg;
};

void usage(std::FILE* f) {
  std::fprintf(f, "usage: objslam-bench-solver [--frames N] [--objects N] [--detections N] [--ceres-every K] [--seed S]\n");
}

/// Parses the command line with the programs' one parser (apps/cli); -1 to
/// go on, else the exit code.
int parse_args(int argc, char** argv, BenchArgs* args) {
  cli::Parser p("objslam-bench-solver");
  p.value("--frames", cli::integer(&args->frames, 1, INT_MAX, "must be a positive integer"))
      .value("--objects", cli::integer(&args->cfg.num_objects, 1, 100000, "must be an integer in [1, 100000]"))
      .value("--detections", cli::integer(&args->cfg.max_detections, 0, INT_MAX, "must be >= 0"))
      .value("--ceres-every", cli::integer(&args->ceres_every, 0, INT_MAX, "must be >= 0 (0: no Ceres runs)"))
      .value("--seed", [args](const std::string& v, std::string* why) {
        return cli::parse_u64(v, &args->cfg.seed) || (*why = "must be a non-negative integer", false);
      });
  switch (p.parse(argc, argv)) {
    case cli::Parser::Result::kOk: break;
    case cli::Parser::Result::kHelp: usage(stdout); return 0;
    case cli::Parser::Result::kError: p.print_error(stderr); usage(stderr); return 2;
  }
  if (args->frames < 10) args->frames = 10;  // the first and last tenth must not be empty
  return -1;
}

/// What the frames measured, reported at the end.
#ifdef OBJSLAM_HAVE_CERES
bool sparse_schur_available() {
  return ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
         ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE);
}
#endif

struct BenchTotals {
  std::vector<double> c_frame, c_opt, t_frame, t_opt, ceres_rel, ceres_ratio, ceres_ms, ours_ms;
  std::vector<double> ceres_dense_ms, ceres_sparse_ms;
  /// By order (bench_frame): Ceres solved before our optimize(), or after it.
  std::vector<double> ceres_ratio_ceres_first, ceres_ratio_ours_first, ours_ms_ceres_first, ours_ms_ours_first;
  std::vector<double> ceres_ms_ceres_first, ceres_ms_ours_first;
  double worst_ms = 0;
  int worst_frame = -1, worst_iters = 0, worst_obs = 0;
  long news = 0, mallocs = 0, total_det = 0, iters = 0, rejected = 0;
  double err_sum_last = 0;
  int err_n = 0;
  bench::Fingerprint fingerprint;  ///< every frame's final cost and newest pose
};

/// The solver and scene of the run, and the buffers its frames reuse.
struct BenchRun {
  const BenchArgs& args;
  solverbench::Scene& scene;
  Solver& solver;
  const FactorParams& fp;
  const SolverParams& sp;
  std::vector<bool> seen;
  std::array<solverbench::Observation, 64> obs;
};

/// Frame f's solve in the totals: times (wall, thread CPU), the worst frame,
/// counters, and the result fingerprint (final cost, newest pose T).
void record_solve(int f, int n, const SolveReport& rep, const Pose& T, double t_add, double c_add, double t_opt,
                  double c_opt, BenchTotals* tot) {
  tot->t_frame.push_back(t_add + t_opt);
  tot->t_opt.push_back(t_opt);
  tot->c_frame.push_back(c_add + c_opt);
  tot->c_opt.push_back(c_opt);
  if (c_opt > tot->worst_ms) {
    tot->worst_ms = c_opt;
    tot->worst_frame = f;
    tot->worst_iters = rep.iterations;
    tot->worst_obs = rep.observations;
  }
  tot->total_det += n;
  tot->iters += rep.iterations;
  tot->rejected += rep.rejected_steps;
  tot->fingerprint.add(&rep.final_cost, 1);
  tot->fingerprint.add(T.R.data(), 9);
  tot->fingerprint.add(T.t.data(), 3);
}

#ifdef OBJSLAM_HAVE_CERES
/// One compared window in the totals: Ceres' best time and final cost against
/// ours (thread CPU ms), by the order the two solved in.
void record_ceres(bool ours_first, double c_ceres, double ms_ceres, double our_cost, double our_ms, BenchTotals* tot) {
  const double ratio = ms_ceres / std::max(1e-6, our_ms);
  tot->ceres_rel.push_back((c_ceres - our_cost) / std::max(1e-300, our_cost));
  tot->ceres_ratio.push_back(ratio);
  (ours_first ? tot->ceres_ratio_ours_first : tot->ceres_ratio_ceres_first).push_back(ratio);
  (ours_first ? tot->ours_ms_ours_first : tot->ours_ms_ceres_first).push_back(our_ms);
  (ours_first ? tot->ceres_ms_ours_first : tot->ceres_ms_ceres_first).push_back(ms_ceres);
  tot->ceres_ms.push_back(ms_ceres);
  tot->ours_ms.push_back(our_ms);
}
#endif

/// Frame f: keyframe and observations added, then optimize(), timed and with
/// the heap counted (Ceres, every ceres_every frames, solves the same window
/// outside the counted region).
void bench_frame(int f, BenchRun& run, BenchTotals& tot) {
  solverbench::Scene& scene = run.scene;
  Solver* solver = &run.solver;
  auto& obs = run.obs;
  auto& seen = run.seen;
  const Pose u = f > 0 ? scene.odometry(f) : Pose{};
  const int n = scene.observe(f, &obs);
  std::array<Quadric, 64> init_q;
  std::array<LandmarkPriors, 64> pri;
  for (int i = 0; i < n; ++i) {
    const int o = static_cast<int>(obs[i].object);
    if (!seen[o]) {
      init_q[i] = scene.initial_guess(o);
      pri[i] = scene.priors(o, run.fp);
    }
  }
  const Mat6 W = scene.odometry_sqrt_info();
  const Pose T0 = scene.true_pose(0);
  const bool compare = run.args.ceres_every > 0 && f > 0 && f % run.args.ceres_every == 0;
  const long n0 = g_news, m0 = g_mallocs;
  g_counting = true;
  const double t0 = now_ms(), c0 = cpu_ms();
  const std::int64_t id = solver->add_keyframe(f, f == 0 ? T0 : solver->latest_pose() * u, u, W);
  for (int i = 0; i < n; ++i) {
    const int o = static_cast<int>(obs[i].object);
    if (!seen[o]) {
      seen[o] = true;
      solver->add_landmark(obs[i].object, init_q[i], pri[i]);
    }
    solver->add_observation(id, obs[i].object, obs[i].box, obs[i].mask);
  }
  g_counting = false;
  const double t_add = now_ms() - t0, c_add = cpu_ms() - c0;
#ifdef OBJSLAM_HAVE_CERES
  // Same window problem, same initial values, built for Ceres here (outside the
  // timed/counted region) with both of Ceres' Schur solvers; the faster one on
  // each problem is Ceres' time (its best setting for this problem, issue 14).
  // The order alternates: on even comparisons Ceres solves first and our
  // optimize() runs right after it (with the caches as Ceres left them), on odd
  // ones ours runs first, as on every other frame, and Ceres after it. The
  // ratio is reported for each order and for both.
  const bool ours_first = compare && (f / std::max(1, run.args.ceres_every)) % 2 == 1;
  std::unique_ptr<CeresWindow> cw_dense, cw_sparse;
  if (compare) {
    cw_dense = build_ceres(*solver, run.sp.max_iterations_online, ceres::DENSE_SCHUR);
    if (sparse_schur_available()) cw_sparse = build_ceres(*solver, run.sp.max_iterations_online, ceres::SPARSE_SCHUR);
  }
  double c_ceres = 0, ms_ceres = 0;
  auto solve_both = [&]() {
    const CeresResult dense = solve_ceres(*cw_dense, *solver);
    CeresResult best = dense;
    if (cw_sparse) {
      const CeresResult sparse = solve_ceres(*cw_sparse, *solver);
      tot.ceres_sparse_ms.push_back(sparse.time_ms);
      if (sparse.time_ms < dense.time_ms) best = sparse;
    }
    tot.ceres_dense_ms.push_back(dense.time_ms);
    c_ceres = best.cost;
    ms_ceres = best.time_ms;
  };
  if (compare && !ours_first) solve_both();
#endif
  g_counting = true;
  const double t1 = now_ms(), c1 = cpu_ms();
  const SolveReport rep = solver->optimize();
  const double t2 = now_ms(), c2 = cpu_ms();
  g_counting = false;
  tot.news += g_news - n0;
  tot.mallocs += g_mallocs - m0;
  record_solve(f, n, rep, solver->latest_pose(), t_add, c_add, t2 - t1, c2 - c1, &tot);
#ifdef OBJSLAM_HAVE_CERES
  if (compare && ours_first) solve_both();
  if (compare) record_ceres(ours_first, c_ceres, ms_ceres, rep.final_cost, c2 - c1, &tot);
#else
  (void)compare;
#endif
  const int frames = run.args.frames;
  if (f >= frames - frames / 10) {
    tot.err_sum_last += (solver->latest_pose().t - scene.true_pose(f).t).norm();
    ++tot.err_n;
  }
}

/// Time, heap, accuracy and counters of the run; the Ceres comparison when built with Ceres.
void print_results(const BenchRun& run, const BenchTotals& tot) {
  const int frames = run.args.frames;
  const SolverParams& sp = run.sp;
  const Solver* solver = &run.solver;
  const auto& c_frame = tot.c_frame;
  const auto& c_opt = tot.c_opt;
  const auto& t_frame = tot.t_frame;
  const auto& t_opt = tot.t_opt;
  const int tenth = std::max(1, frames / 10);
  const std::vector<double> first(c_frame.begin(), c_frame.begin() + tenth);
  const std::vector<double> last(c_frame.end() - tenth, c_frame.end());
  std::printf("objslam-bench-solver: %d online frames, %d objects, %.2f detections/frame, window %d\n", frames,
              run.args.cfg.num_objects, static_cast<double>(tot.total_det) / frames, sp.window_keyframes);
  std::printf("per-frame thread CPU time (add keyframe + observations + optimize), ms: p50 %.3f  p99 %.3f  max %.3f\n",
              percentile(c_frame, 0.5), percentile(c_frame, 0.99), percentile(c_frame, 1.0));
  std::printf("optimize() only, thread CPU ms: p50 %.3f  p99 %.3f  max %.3f\n", percentile(c_opt, 0.5),
              percentile(c_opt, 0.99), percentile(c_opt, 1.0));
  std::printf("per-frame wall time (same), ms: p50 %.3f  p99 %.3f  max %.3f\n",
              percentile(t_frame, 0.5), percentile(t_frame, 0.99), percentile(t_frame, 1.0));
  std::printf("optimize() only, wall ms: p50 %.3f  p99 %.3f  max %.3f\n", percentile(t_opt, 0.5), percentile(t_opt, 0.99),
              percentile(t_opt, 1.0));
  std::printf("thread CPU p99 first 10%%: %.3f ms, last 10%%: %.3f ms, ratio %.3f\n", percentile(first, 0.99),
              percentile(last, 0.99), percentile(last, 0.99) / percentile(first, 0.99));
  std::printf("slowest optimize(): frame %d, %.3f ms CPU, %d iterations, %d observations\n", tot.worst_frame,
              tot.worst_ms, tot.worst_iters, tot.worst_obs);
  std::printf("mean LM iterations/frame %.2f, rejected steps/frame %.3f\n", static_cast<double>(tot.iters) / frames,
              static_cast<double>(tot.rejected) / frames);
  std::printf("heap allocations after init: operator new %ld, malloc family %ld\n", tot.news, tot.mallocs);
  std::printf("memory: sizeof(Solver) %zu B + init-allocated %zu B = %.2f MB\n", sizeof(Solver),
              solver->allocated_bytes(), static_cast<double>(sizeof(Solver) + solver->allocated_bytes()) / 1048576.0);
  std::printf("mean position error, last 10%% of frames: %.3f m\n", tot.err_n ? tot.err_sum_last / tot.err_n : 0.0);
  std::printf("result fingerprint (final costs, newest poses; bit-identical runs agree): %016llx\n",
              static_cast<unsigned long long>(tot.fingerprint.h));
  const SolverCounters& c = solver->counters();
  std::printf("counters: marginalized %llu, obs refused %llu, landmarks pruned %llu, failed factorizations %llu\n",
              static_cast<unsigned long long>(c.keyframes_marginalized),
              static_cast<unsigned long long>(c.observations_refused),
              static_cast<unsigned long long>(c.landmarks_pruned),
              static_cast<unsigned long long>(c.failed_factorizations));
#ifdef OBJSLAM_HAVE_CERES
  if (!tot.ceres_rel.empty()) {
    std::vector<double> abs_rel;
    for (double r : tot.ceres_rel) abs_rel.push_back(std::fabs(r));
    std::printf("Ceres %s on %zu window problems (LM, %d iterations max, 1 thread; analytic Jacobians):\n",
                CERES_VERSION_STRING, tot.ceres_rel.size(), sp.max_iterations_online);
    std::printf("  Solve() thread CPU medians: DENSE_SCHUR %.3f ms, SPARSE_SCHUR %s; Ceres' time = the faster per problem\n",
                percentile(tot.ceres_dense_ms, 0.5),
                tot.ceres_sparse_ms.empty()
                    ? "not available"
                    : (std::to_string(percentile(tot.ceres_sparse_ms, 0.5)).substr(0, 5) + " ms").c_str());
    std::printf("  final cost (ceres - ours)/ours: median %.2e, median |.| %.2e, max |.| %.2e\n",
                percentile(tot.ceres_rel, 0.5), percentile(abs_rel, 0.5), percentile(abs_rel, 1.0));
    std::printf("  thread CPU time of Solve() %.3f ms vs our optimize() %.3f ms (medians); ratio ceres/ours median %.1f\n",
                percentile(tot.ceres_ms, 0.5), percentile(tot.ours_ms, 0.5), percentile(tot.ceres_ratio, 0.5));
    std::printf("  by order (medians): Ceres first, ours right after it: %zu problems, Ceres %.3f ms, ours %.3f ms, "
                "ratio %.1f; ours first, Ceres after it: %zu problems, Ceres %.3f ms, ours %.3f ms, ratio %.1f\n",
                tot.ceres_ratio_ceres_first.size(), percentile(tot.ceres_ms_ceres_first, 0.5),
                percentile(tot.ours_ms_ceres_first, 0.5), percentile(tot.ceres_ratio_ceres_first, 0.5),
                tot.ceres_ratio_ours_first.size(), percentile(tot.ceres_ms_ours_first, 0.5),
                percentile(tot.ours_ms_ours_first, 0.5), percentile(tot.ceres_ratio_ours_first, 0.5));
  }
#else
  std::printf("Ceres comparison: not built (Ceres not found)\n");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  BenchArgs args;
  const int parsed = parse_args(argc, argv, &args);
  if (parsed >= 0) return parsed;
  solverbench::Scene scene(args.cfg);
  FactorParams fp;
  SolverParams sp;
  auto solver = std::make_unique<Solver>();
  if (solver->init(Solver::Mode::kOnline, sp, fp, scene.K()) != Status::kOk) {
    std::fprintf(stderr, "init failed\n");
    return 1;
  }
  BenchTotals tot;
  tot.t_frame.reserve(args.frames);
  tot.t_opt.reserve(args.frames);
  BenchRun run{args, scene, *solver, fp, sp, std::vector<bool>(args.cfg.num_objects, false), {}};
  for (int f = 0; f < args.frames; ++f) bench_frame(f, run, tot);
  print_results(run, tot);
  return 0;
}
