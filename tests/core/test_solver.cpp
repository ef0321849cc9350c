// Solver: Schur/LM against a brute-force dense Gauss-Newton, monotone cost,
// online vs batch against ground truth, capacities, ill-conditioning,
// determinism, invalid input.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "objslam/core/solver/dense_cholesky.hpp"
#include "objslam/core/solver/solver.hpp"
#include "objslam/solverbench/solver_scene.hpp"

using namespace objslam;
using solverbench::Rng;

namespace {

// ---------------------------------------------------------------------------
// Brute-force reference: dense Jacobian of every residual, LM on the full
// normal equations (no Schur, Eigen LDLT).
// ---------------------------------------------------------------------------
struct DenseProblem {
  const Solver* s = nullptr;
  std::vector<int> lm_slots;  // landmarks in the problem
  int np = 0;
  int dim() const { return 6 * np + 9 * static_cast<int>(lm_slots.size()); }

  void build(const Solver& solver) {
    s = &solver;
    np = solver.window_size();
    for (int i = 0; i < Solver::landmark_slots(); ++i) {
      LandmarkView v;
      if (solver.landmark_view(i, &v) && v.window_obs > 0) lm_slots.push_back(i);
    }
  }
  int lm_index(std::uint32_t id) const {
    for (std::size_t a = 0; a < lm_slots.size(); ++a) {
      LandmarkView v;
      s->landmark_view(lm_slots[a], &v);
      if (v.id == id) return static_cast<int>(a);
    }
    return -1;
  }
  // Residuals and Jacobian at (poses, quads); returns the cost (sum of term costs).
  double eval(const std::vector<Pose>& P, const std::vector<Quadric>& Q, Eigen::VectorXd* r, Eigen::MatrixXd* J) const {
    std::vector<std::pair<Eigen::VectorXd, Eigen::MatrixXd>> rows;
    double cost = 0;
    const int n = dim();
    const auto add = [&](const Eigen::VectorXd& ri, const Eigen::MatrixXd& Ji, double c) {
      rows.emplace_back(ri, Ji);
      cost += c;
    };
    for (int k = 0; k < np; ++k) {
      KeyframeView kv;
      s->window_keyframe(k, &kv);
      if (kv.has_prior) {
        Vec6 rr;
        Mat6 JJ;
        eval_pose_linear_prior(P[k], kv.prior_ref, kv.prior_A, kv.prior_b, &rr, &JJ);
        Eigen::MatrixXd Jf = Eigen::MatrixXd::Zero(6, n);
        Jf.block(0, 6 * k, 6, 6) = JJ;
        add(rr, Jf, 0.5 * rr.squaredNorm());
      }
      if (kv.has_odom) {
        OdometryEval e;
        REQUIRE(eval_odometry(P[k - 1], P[k], kv.odom, kv.odom_sqrt_info, &e) == Status::kOk);
        Eigen::MatrixXd Jf = Eigen::MatrixXd::Zero(6, n);
        Jf.block(0, 6 * (k - 1), 6, 6) = e.J_i;
        Jf.block(0, 6 * k, 6, 6) = e.J_j;
        add(e.r, Jf, e.cost);
      }
      for (int j = 0; j < kv.num_obs; ++j) {
        ObservationView ov;
        s->window_observation(k, j, &ov);
        const int a = lm_index(ov.landmark);
        BoxEval e;
        if (eval_box(P[k], Q[a], s->intrinsics(), ov.box, ov.mask, s->factor_params(), &e, ov.weight) != Status::kOk)
          continue;
        // An observation whose depth term does not evaluate is dropped with its box.
        DepthObsEval de;
        if (ov.has_depth &&
            eval_depth_obs(P[k], Q[a], ov.depth, s->factor_params(), &de, ov.weight) != Status::kOk)
          continue;
        if (ov.has_depth) {
          Eigen::MatrixXd Jd = Eigen::MatrixXd::Zero(1, n);
          Jd.block(0, 6 * k, 1, 6) = de.J_x;
          Jd.block(0, 6 * np + 9 * a, 1, 9) = de.J_q;
          add(Eigen::VectorXd::Constant(1, de.r), Jd, de.cost);
        }
        Eigen::MatrixXd Jf = Eigen::MatrixXd::Zero(4, n);
        Jf.block(0, 6 * k, 4, 6) = e.J_x;
        Jf.block(0, 6 * np + 9 * a, 4, 9) = e.J_q;
        add(e.r, Jf, e.cost);
        CentroidObsEval ce;
        if (ov.has_centroid && eval_centroid_obs(P[k], Q[a], ov.centroid_c, ov.centroid_sigma, s->factor_params(), &ce,
                                                 ov.weight) == Status::kOk) {
          Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(3, n);
          Jc.block(0, 6 * k, 3, 6) = ce.J_x;
          Jc.block(0, 6 * np + 9 * a, 3, 9) = ce.J_q;
          add(ce.r, Jc, ce.cost);
        }
      }
    }
    for (std::size_t a = 0; a < lm_slots.size(); ++a) {
      LandmarkView v;
      s->landmark_view(lm_slots[a], &v);
      const int c0 = 6 * np + 9 * static_cast<int>(a);
      const auto add3 = [&](Status st, const Prior3Eval& e) {
        if (st != Status::kOk) return;
        Eigen::MatrixXd Jf = Eigen::MatrixXd::Zero(3, n);
        Jf.block(0, c0, 3, 9) = e.J_q;
        add(e.r, Jf, e.cost);
      };
      Prior3Eval e;
      if (v.priors.use_size) add3(eval_size_prior(Q[a], v.priors.s_hat_sorted, v.priors.size_sigma, &e, v.priors.size_up_axis), e);
      if (v.priors.use_orientation) add3(eval_orientation_prior(Q[a], v.priors.R_alpha, v.priors.rot_sigma, &e), e);
      if (v.priors.use_centroid) add3(eval_centroid_prior(Q[a], v.priors.t_alpha, v.priors.centroid_sigma, &e), e);
      if (!(v.priors.use_size && v.priors.use_orientation && v.priors.use_centroid)) {
        Vec9 rr;
        Mat9 JJ;
        eval_weak_prior(Q[a], v.initial, v.priors, s->params(), &rr, &JJ);
        Eigen::MatrixXd Jf = Eigen::MatrixXd::Zero(9, n);
        Jf.block(0, c0, 9, 9) = JJ;
        add(rr, Jf, 0.5 * rr.squaredNorm());
      }
      if (v.has_marginal) {
        Vec9 rr;
        Mat9 JJ;
        eval_quadric_linear_prior(Q[a], v.marginal_ref, v.marginal_A, v.marginal_b, &rr, &JJ);
        Eigen::MatrixXd Jf = Eigen::MatrixXd::Zero(9, n);
        Jf.block(0, c0, 9, 9) = JJ;
        add(rr, Jf, 0.5 * rr.squaredNorm());
      }
    }
    int m = 0;
    for (auto& rw : rows) m += static_cast<int>(rw.first.size());
    r->resize(m);
    J->resize(m, n);
    int o = 0;
    for (auto& rw : rows) {
      const int h = static_cast<int>(rw.first.size());
      r->segment(o, h) = rw.first;
      J->middleRows(o, h) = rw.second;
      o += h;
    }
    return cost;
  }

  // Dense LM to convergence from the solver's current values.
  double solve(std::vector<Pose>* P, std::vector<Quadric>* Q) const {
    P->clear();
    Q->clear();
    for (int k = 0; k < np; ++k) {
      KeyframeView kv;
      s->window_keyframe(k, &kv);
      P->push_back(kv.T);
    }
    for (int sl : lm_slots) {
      LandmarkView v;
      s->landmark_view(sl, &v);
      Q->push_back(v.q);
    }
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    double cost = eval(*P, *Q, &r, &J);
    double lambda = 1e-4;
    for (int it = 0; it < 300; ++it) {
      const Eigen::MatrixXd H = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r;
      Eigen::MatrixXd Hd = H;
      for (int i = 0; i < H.rows(); ++i) Hd(i, i) += lambda * std::max(H(i, i), 1e-6);
      const Eigen::VectorXd dx = Hd.ldlt().solve(-g);
      std::vector<Pose> P2 = *P;
      std::vector<Quadric> Q2 = *Q;
      for (int k = 0; k < np; ++k) P2[k] = se3::retract((*P)[k], dx.segment<6>(6 * k));
      for (std::size_t a = 0; a < Q2.size(); ++a) Q2[a] = retract((*Q)[a], dx.segment<9>(6 * np + 9 * static_cast<int>(a)));
      Eigen::VectorXd r2;
      Eigen::MatrixXd J2;
      const double c2 = eval(P2, Q2, &r2, &J2);
      if (c2 < cost) {
        const bool done = cost - c2 < 1e-14 * cost;
        *P = P2;
        *Q = Q2;
        r = r2;
        J = J2;
        cost = c2;
        lambda = std::max(lambda / 10, 1e-12);
        if (done) break;
      } else {
        lambda *= 10;
        if (lambda > 1e12) break;
      }
    }
    return cost;
  }
};

// Small random problem: a few cameras along x looking along world +y at a few
// quadrics 3-5 m away.
struct SmallProblem {
  std::vector<Pose> true_poses;
  std::vector<Quadric> true_quads;
};

/// centroid_sigma > 0: every box comes with a depth centroid observation,
/// the true camera-frame centre plus N(0, centroid_sigma^2) per axis.
/// depth_sigma > 0: every box comes with a surface depth observation, the
/// true first-surface depth on its centre's ray plus N(0, depth_sigma^2).
/// approach: the cameras move 2 m towards the objects as they cross 1 m
/// (instead of crossing 3 m at a constant distance).
void build_small(Solver* s, std::uint64_t seed, int nposes, int nlm, Solver::Mode mode, const FactorParams& fp,
                 SmallProblem* truth, bool priors_on = true, double centroid_sigma = 0.0, double odom_scale = 1.0,
                 double depth_sigma = 0.0, bool approach = false) {
  Rng rng(seed);
  const Intrinsics K = solverbench::scene_intrinsics();
  SolverParams sp;
  sp.max_iterations_batch = 100;
  sp.max_iterations_online = 100;
  sp.relative_cost_tol = 1e-12;
  sp.step_tol = 1e-12;
  // Full pose-landmark coupling from the first observation: these problems
  // check the Schur/LM arithmetic against a dense reference of the whole
  // objective (maturity and the chi^2 gate have their own test).
  sp.mature_min_observations = 0;
  sp.mature_min_parallax_deg = 0;
  REQUIRE(s->init(mode, sp, fp, K) == Status::kOk);
  truth->true_poses.clear();
  truth->true_quads.clear();
  for (int k = 0; k < nposes; ++k) {
    // Cameras on a 3 m baseline, all looking at (0, 4, 1.0).
    // One draw per statement, in x86-64's order (solverbench::Rng::normal3).
    const double cz = 1.4 + 0.05 * rng.normal(), cy = 0.1 * rng.normal();
    const double f = static_cast<double>(k) / std::max(1, nposes - 1);
    const Vec3 c = approach ? Vec3(-0.5 + f, -2.0 + 2.0 * f + cy, cz) : Vec3(-1.5 + 3.0 * f, cy, cz);
    const Vec3 d = Vec3(0, 4, 1.0) - c;
    truth->true_poses.push_back(solverbench::camera_pose(c, std::atan2(d.y(), d.x()) + 0.03 * rng.normal(),
                                                        std::atan2(d.z(), d.head<2>().norm())));
  }
  for (int i = 0; i < nlm; ++i) {
    Quadric q;
    const double sz = rng.uniform(0.25, 0.5), sy = rng.uniform(0.2, 0.4), sx = rng.uniform(0.2, 0.4);
    q.s = Vec3(sx, sy, sz);
    q.R = solverbench::yaw_rotation(rng.uniform(-M_PI, M_PI));
    const double tz = rng.uniform(0.6, 1.4), ty = rng.uniform(3.2, 4.8), tx = rng.uniform(-1.2, 1.2);
    q.t = Vec3(tx, ty, tz);
    truth->true_quads.push_back(q);
  }
  const Mat6 W = Mat6::Identity() * 50.0;
  for (int k = 0; k < nposes; ++k) {
    Pose u = k > 0 ? truth->true_poses[k - 1].inverse() * truth->true_poses[k] : Pose{};
    Vec6 n;
    for (int i = 0; i < 6; ++i) n(i) = 0.01 * rng.normal();
    u = se3::retract(u, n);
    u.t *= odom_scale;
    Pose init = k == 0 ? truth->true_poses[0] : s->latest_pose() * u;
    REQUIRE(s->add_keyframe(1000 * k, init, u, W) == k);
  }
  for (int i = 0; i < nlm; ++i) {
    Quadric q0 = truth->true_quads[i];
    q0.t += rng.normal3(0.2);
    q0.s = (q0.s.array() * (1.0 + 0.15 * rng.normal3(1.0).array())).matrix();
    q0.R = q0.R * so3::Exp(rng.normal3(0.1));
    LandmarkPriors pr;
    if (priors_on) {
      pr.use_size = true;
      pr.s_hat_sorted = sorted3(truth->true_quads[i].s);
      pr.size_sigma = 0.5 * pr.s_hat_sorted;
      pr.use_orientation = true;
      pr.R_alpha = truth->true_quads[i].R;
      pr.rot_sigma = Vec3(fp.k_x, fp.k_y, fp.k_z);
    }
    REQUIRE(s->add_landmark(100 + i, q0, pr) == Status::kOk);
  }
  for (int k = 0; k < nposes; ++k) {
    for (int i = 0; i < nlm; ++i) {
      Box b;
      if (predict_box(truth->true_poses[k], truth->true_quads[i], K, &b) != Status::kOk) continue;
      for (int c = 0; c < 4; ++c) b(c) += 1.5 * rng.normal();
      BoxMask m = border_mask(b, K, fp.border_margin_px);
      if (m.count() == 0) continue;
      if (centroid_sigma > 0) {
        const Vec3 c = truth->true_poses[k].inverse() * truth->true_quads[i].t + rng.normal3(centroid_sigma);
        REQUIRE(s->add_observation(k, 100 + i, b, m, &c, centroid_sigma) == Status::kOk);
        continue;
      }
      if (depth_sigma > 0) {
        DepthMeasurement dm;
        dm.ray = Vec3((0.5 * (b(0) + b(2)) - K.cx) / K.fx, (0.5 * (b(1) + b(3)) - K.cy) / K.fy, 1.0);
        REQUIRE(predict_surface_depth(truth->true_poses[k], truth->true_quads[i], dm.ray, &dm.z, nullptr, nullptr) ==
                Status::kOk);
        dm.z += depth_sigma * rng.normal();
        dm.sigma = depth_sigma;
        REQUIRE(s->add_observation(k, 100 + i, b, m, nullptr, 0.0, &dm) == Status::kOk);
        continue;
      }
      REQUIRE(s->add_observation(k, 100 + i, b, m) == Status::kOk);
    }
  }
}

double pose_error(const Solver& s, const SmallProblem& t) {
  double e = 0;
  for (std::size_t k = 0; k < t.true_poses.size(); ++k) {
    Pose p;
    REQUIRE(s.pose(static_cast<std::int64_t>(k), &p));
    e += (p.t - t.true_poses[k].t).squaredNorm();
  }
  return std::sqrt(e / t.true_poses.size());
}
double lm_error(const Solver& s, const SmallProblem& t) {
  double e = 0;
  for (std::size_t i = 0; i < t.true_quads.size(); ++i) {
    Quadric q;
    REQUIRE(s.landmark(static_cast<std::uint32_t>(100 + i), &q));
    e += (q.t - t.true_quads[i].t).squaredNorm();
  }
  return std::sqrt(e / t.true_quads.size());
}

}  // namespace

TEST_CASE("dense Cholesky matches Eigen LLT", "[solver]") {
  Rng rng(7);
  for (int n : {1, 6, 13, 48}) {
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = rng.normal();
    const Eigen::MatrixXd A = M * M.transpose() + Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) b(i) = rng.normal();
    const int ld = n + 3;
    std::vector<double> buf(static_cast<std::size_t>(ld) * n, 0.0);
    for (int c = 0; c < n; ++c)
      for (int r = 0; r <= c; ++r) buf[static_cast<std::size_t>(c) * ld + r] = A(r, c);
    std::vector<double> work(static_cast<std::size_t>(n));
    REQUIRE(dense::cholesky_upper(buf.data(), n, ld, work.data()));
    Eigen::VectorXd x = b;
    dense::cholesky_solve_upper(buf.data(), n, ld, x.data());
    const Eigen::VectorXd xr = A.llt().solve(b);
    REQUIRE((x - xr).norm() <= 1e-10 * (1.0 + xr.norm()));
  }
  // Indefinite matrix is refused.
  std::vector<double> bad = {1.0, 2.0, 2.0, 1.0};  // [[1,2],[2,1]]
  std::vector<double> work2(2);
  REQUIRE_FALSE(dense::cholesky_upper(bad.data(), 2, 2, work2.data()));
}

TEST_CASE("batch Schur/LM reaches the brute-force dense GN minimum, cost monotone", "[solver]") {
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  fp.box_pose_gate_chi2 = 1e300;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    auto s = std::make_unique<Solver>();
    SmallProblem t;
    build_small(s.get(), seed, 4 + static_cast<int>(seed % 3), 3 + static_cast<int>(seed % 2), Solver::Mode::kBatch, fp, &t);
    DenseProblem dp;
    dp.build(*s);
    REQUIRE(dp.lm_slots.size() >= 3);
    std::vector<Pose> P;
    std::vector<Quadric> Q;
    const double c_dense = dp.solve(&P, &Q);
    const double lm_e0 = lm_error(*s, t), pose_e0 = pose_error(*s, t);
    const SolveReport rep = s->optimize();
    REQUIRE(lm_error(*s, t) < lm_e0);
    REQUIRE(pose_error(*s, t) < pose_e0 + 0.02);
    INFO("seed " << seed << " initial " << rep.initial_cost << " final " << rep.final_cost << " dense " << c_dense);
    REQUIRE(rep.status == Status::kOk);
    REQUIRE(rep.accepted_steps > 0);
    REQUIRE(rep.final_cost < rep.initial_cost);
    REQUIRE(std::fabs(rep.final_cost - c_dense) <= 1e-6 * c_dense);
    // Same state.
    for (int k = 0; k < dp.np; ++k) {
      Pose p;
      REQUIRE(s->pose(k, &p));
      REQUIRE((p.t - P[k].t).norm() < 1e-5);
      REQUIRE((p.R - P[k].R).norm() < 1e-5);
    }
    for (std::size_t a = 0; a < dp.lm_slots.size(); ++a) {
      LandmarkView v;
      REQUIRE(s->landmark_view(dp.lm_slots[a], &v));
      REQUIRE((v.q.t - Q[a].t).norm() < 1e-4);
      REQUIRE((v.q.s - Q[a].s).norm() < 1e-4);
    }
    // Monotone non-increasing over accepted iterations.
    REQUIRE(rep.cost_history.size() == static_cast<std::size_t>(rep.accepted_steps) + 1);
    for (std::size_t i = 1; i < rep.cost_history.size(); ++i) REQUIRE(rep.cost_history[i] <= rep.cost_history[i - 1]);
    // The reported cost is the objective of window_cost at the final state.
    REQUIRE(std::fabs(s->window_cost(nullptr, nullptr) - rep.final_cost) <= 1e-9 * rep.final_cost);
  }
}

namespace {
/// Schur/LM against the dense reference on build_small problems whose boxes
/// come with centroid (centroid_sigma > 0) or surface depth (depth_sigma > 0)
/// observations, batch and online. approach: build_small's (surface depths:
/// with the crossing cameras, two of the three seeds have minima that the
/// two LMs reach differently, the landmarks' extent along the rays trading
/// against the cameras' positions).
void check_depth_terms_against_dense(double centroid_sigma, double depth_sigma, bool approach) {
  FactorParams fp;  // no kernel: the dense reference's plain LM can stop on a Huber kink
  fp.box_kernel = RobustKernel::kNone;
  fp.box_pose_gate_chi2 = 1e300;
  for (std::uint64_t seed = 5; seed <= 7; ++seed) {
    for (Solver::Mode mode : {Solver::Mode::kBatch, Solver::Mode::kOnline}) {
      auto s = std::make_unique<Solver>();
      SmallProblem t;
      build_small(s.get(), seed, 5, 3, mode, fp, &t, true, centroid_sigma, 1.0, depth_sigma, approach);
      ObservationView ov;
      REQUIRE(s->window_observation(0, 0, &ov));
      REQUIRE(ov.has_centroid == (centroid_sigma > 0));
      REQUIRE(ov.centroid_sigma == centroid_sigma);
      REQUIRE(ov.has_depth == (depth_sigma > 0));
      REQUIRE(ov.depth.sigma == (depth_sigma > 0 ? depth_sigma : 0.0));
      DenseProblem dp;
      dp.build(*s);
      std::vector<Pose> P;
      std::vector<Quadric> Q;
      for (int k = 0; k < dp.np; ++k) {
        KeyframeView kv;
        REQUIRE(s->window_keyframe(k, &kv));
        P.push_back(kv.T);
      }
      for (int sl : dp.lm_slots) {
        LandmarkView v;
        REQUIRE(s->landmark_view(sl, &v));
        Q.push_back(v.q);
      }
      Eigen::VectorXd r;
      Eigen::MatrixXd J;
      const double c0 = dp.eval(P, Q, &r, &J);
      // The solver's objective at the start holds the same centroid / depth terms.
      REQUIRE(std::fabs(s->window_cost(nullptr, nullptr) - c0) <= 1e-9 * c0);
      const double c_dense = dp.solve(&P, &Q);
      const SolveReport rep = s->optimize();
      INFO("seed " << seed << " final " << rep.final_cost << " dense " << c_dense);
      REQUIRE(rep.status == Status::kOk);
      REQUIRE(std::fabs(rep.final_cost - c_dense) <= 1e-6 * c_dense);
      for (int k = 0; k < dp.np; ++k) {
        Pose p;
        REQUIRE(s->pose(k, &p));
        REQUIRE((p.t - P[k].t).norm() < 1e-5);
      }
    }
  }
}

// Boxes are bearings: scaling the whole scene about any point keeps every
// box, so without size priors an odometry that is 15 % long keeps its scale.
// Depth centroids, or surface depths, give every keyframe metric range; at
// 5 mm they outweigh build_small's 2 cm odometry steps (centroids at 3 cm: the
// two are about even and the optimum lies between, 0.28 -> 0.21 m on seed 11,
// as it should).
void check_scale_corrected(double centroid_sigma, double depth_sigma, bool priors_and_approach, double max_ratio) {
  FactorParams fp;
  // The landmarks start near the truth, the poses at the long odometry: the
  // boxes' pose gate would keep every object off the poses (its own test),
  // and far from the minimum the Huber kernel gives their residuals little
  // weight: this checks the information, not the kernel.
  fp.box_pose_gate_chi2 = 1e300;
  fp.box_kernel = RobustKernel::kNone;
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    auto a = std::make_unique<Solver>(), b = std::make_unique<Solver>();
    SmallProblem ta, tb;
    const bool pa = priors_and_approach;
    build_small(a.get(), seed, 6, 4, Solver::Mode::kBatch, fp, &ta, pa, 0.0, 1.15, 0.0, pa);
    build_small(b.get(), seed, 6, 4, Solver::Mode::kBatch, fp, &tb, pa, centroid_sigma, 1.15, depth_sigma, pa);
    const SolveReport ra = a->optimize(), rb = b->optimize();
    REQUIRE(ra.status == Status::kOk);
    REQUIRE(rb.status == Status::kOk);
    const double ea = pose_error(*a, ta), eb = pose_error(*b, tb);
    INFO("seed " << seed << ": boxes only " << ea << " m, with depth terms " << eb << " m; steps " << ra.accepted_steps
                 << " / " << rb.accepted_steps << ", cost " << ra.initial_cost << " -> " << ra.final_cost << " / "
                 << rb.initial_cost << " -> " << rb.final_cost << " iterations " << rb.iterations);
    REQUIRE(ea > 0.05);
    REQUIRE(eb < max_ratio * ea);
  }
}
}  // namespace

TEST_CASE("depth centroid observations: Schur/LM agrees with the dense reference", "[solver][centroid]") {
  check_depth_terms_against_dense(0.05, 0.0, false);
}

TEST_CASE("depth centroid observations correct an odometry's scale error", "[solver][centroid]") {
  check_scale_corrected(0.005, 0.0, false, 0.3);
}

TEST_CASE("surface depth observations: Schur/LM agrees with the dense reference", "[solver][depth]") {
  check_depth_terms_against_dense(0.0, 0.02, true);
}

// A surface depth is one range, not a 3-D point: with the crossing cameras
// and no size priors the landmarks' extent along the rays absorbs most of the
// scale (0.28 -> 0.25 m on seed 11), and the crossing cameras' lateral scale
// error stays invisible to a range. Cameras that approach the objects, and
// size priors that hold the extents, let it show: 0.21-0.23 m -> 0.08-0.12 m.
TEST_CASE("surface depth observations correct an odometry's scale error", "[solver][depth]") {
  check_scale_corrected(0.0, 0.005, true, 0.6);
}

TEST_CASE("Huber kernel: Schur/LM agrees with the dense reference too", "[solver]") {
  FactorParams fp;  // default Huber
  fp.box_kernel_width = 0.5;
  auto s = std::make_unique<Solver>();
  SmallProblem t;
  build_small(s.get(), 11, 5, 4, Solver::Mode::kBatch, fp, &t);
  DenseProblem dp;
  dp.build(*s);
  std::vector<Pose> P;
  std::vector<Quadric> Q;
  const double c_dense = dp.solve(&P, &Q);
  const SolveReport rep = s->optimize();
  REQUIRE(rep.final_cost < rep.initial_cost);
  REQUIRE(std::fabs(rep.final_cost - c_dense) <= 1e-5 * c_dense);
  for (std::size_t i = 1; i < rep.cost_history.size(); ++i) REQUIRE(rep.cost_history[i] <= rep.cost_history[i - 1]);
}

TEST_CASE("online and batch both reduce the error against ground truth", "[solver]") {
  FactorParams fp;
  // This case checks the solver's machinery (LM, Schur, marginalisation) on a
  // problem whose factor model matches its data: the scene's boxes carry a
  // constant pixel noise (solver_scene.hpp, box_noise_px), so no
  // size-relative term, and every landmark is coupled from its first view, as
  // in the dense-reference problems (maturity and the gate have their own
  // cases). With the real-detector defaults (sigma_rel 0.05, maturity at 10
  // views) the objects did not beat this scene's dead reckoning on aarch64,
  // where its draws differ: online 0.040 m vs 0.036 m (x86-64: 0.036 vs
  // 0.066 m). That is the back-end fidelity question of docs/SOLVER.md, not a
  // property of the solver's arithmetic.
  fp.sigma_rel = 0.0;
  solverbench::SceneConfig cfg;
  cfg.num_objects = 12;
  cfg.seed = 5;
  // (the firmware profile's batch holds only 32 keyframes)
  const int frames = std::min(120, static_cast<int>(cap::kBatchKeyframes));
  for (Solver::Mode mode : {Solver::Mode::kOnline, Solver::Mode::kBatch}) {
    solverbench::Scene scene(cfg);
    auto s = std::make_unique<Solver>();
    SolverParams sp;
    sp.window_keyframes = 8;
    sp.mature_min_observations = 0;
    sp.mature_min_parallax_deg = 0;
    REQUIRE(s->init(mode, sp, fp, scene.K()) == Status::kOk);
    std::vector<Pose> dead;  // dead reckoning (initial values)
    std::vector<bool> seen(cfg.num_objects, false);
    std::vector<Quadric> init_q(cfg.num_objects);
    std::array<solverbench::Observation, 64> obs;
    Pose dr = scene.true_pose(0);
    double init_lm_err = 0;
    int n_init = 0;
    for (int f = 0; f < frames; ++f) {
      const Pose u = f > 0 ? scene.odometry(f) : Pose{};
      if (f > 0) dr = dr * u;
      dead.push_back(dr);
      const Pose init = f == 0 ? scene.true_pose(0) : s->latest_pose() * u;
      const std::int64_t id = s->add_keyframe(f, init, u, scene.odometry_sqrt_info());
      REQUIRE(id == f);
      const int n = scene.observe(f, &obs);
      for (int i = 0; i < n; ++i) {
        const int o = static_cast<int>(obs[i].object);
        if (!seen[o]) {
          seen[o] = true;
          init_q[o] = scene.initial_guess(o);
          init_lm_err += (init_q[o].t - scene.objects()[o].t).norm();
          ++n_init;
          REQUIRE(s->add_landmark(obs[i].object, init_q[o], scene.priors(o, fp)) == Status::kOk);
        }
        REQUIRE(s->add_observation(id, obs[i].object, obs[i].box, obs[i].mask) == Status::kOk);
      }
      if (mode == Solver::Mode::kOnline) {
        const SolveReport r = s->optimize();
        REQUIRE(r.status == Status::kOk);
        REQUIRE(std::isfinite(r.final_cost));
        REQUIRE(r.final_cost <= r.initial_cost);
      }
    }
    if (mode == Solver::Mode::kBatch) {
      const SolveReport r = s->optimize();
      REQUIRE(r.final_cost < r.initial_cost);
    }
    REQUIRE(n_init >= 5);
    // Landmark centroid error shrinks; final pose error below dead reckoning.
    double lm_err = 0;
    for (int o = 0; o < cfg.num_objects; ++o) {
      if (!seen[o]) continue;
      Quadric q;
      REQUIRE(s->landmark(o, &q));
      lm_err += (q.t - scene.objects()[o].t).norm();
    }
    double e_dr = 0, e_s = 0;
    for (int f = 0; f < frames; ++f) {
      Pose p;
      REQUIRE(s->pose(f, &p));
      e_s += (p.t - scene.true_pose(f).t).norm();
      e_dr += (dead[f].t - scene.true_pose(f).t).norm();
    }
    INFO("mode " << int(mode) << " lm " << lm_err / n_init << " vs init " << init_lm_err / n_init << "; pose "
                 << e_s / frames << " vs dead reckoning " << e_dr / frames);
    REQUIRE(lm_err < 0.8 * init_lm_err);
    REQUIRE(e_s < e_dr);
    if (mode == Solver::Mode::kOnline) REQUIRE(s->counters().keyframes_marginalized == frames - 8);
  }
}

namespace {
// Replays the 6 keyframes of a batch problem through an online solver.
std::unique_ptr<Solver> replay_online(const Solver& s, const SolverParams& sp, const FactorParams& fp) {
  auto on = std::make_unique<Solver>();
  REQUIRE(on->init(Solver::Mode::kOnline, sp, fp, s.intrinsics()) == Status::kOk);
  for (int a = 0; a < Solver::landmark_slots(); ++a) {
    LandmarkView v;
    if (s.landmark_view(a, &v)) REQUIRE(on->add_landmark(v.id, v.q, v.priors) == Status::kOk);
  }
  for (int k = 0; k < s.window_size(); ++k) {
    KeyframeView kv;
    REQUIRE(s.window_keyframe(k, &kv));
    REQUIRE(on->add_keyframe(kv.t_ns, kv.T, kv.odom, kv.odom_sqrt_info) == k);
    for (int j = 0; j < kv.num_obs; ++j) {
      ObservationView ov;
      REQUIRE(s.window_observation(k, j, &ov));
      REQUIRE(on->add_observation(k, ov.landmark, ov.box, ov.mask) == Status::kOk);
    }
    on->optimize();
  }
  return on;
}
}  // namespace

TEST_CASE("keyframes leaving the window keep their boxes as fixed-pose factors, the oldest folded when full",
          "[solver]") {
  FactorParams fp;
  auto s = std::make_unique<Solver>();
  SmallProblem t;
  build_small(s.get(), 3, 6, 3, Solver::Mode::kBatch, fp, &t);
  SolverParams sp;
  sp.window_keyframes = 3;  // 3 of the 6 keyframes leave
  for (int cap_n : {8, 2}) {
    sp.fixed_observations = cap_n;
    auto on = replay_online(*s, sp, fp);
    int seen = 0;
    for (int a = 0; a < Solver::landmark_slots(); ++a) {
      LandmarkView v;
      if (!on->landmark_view(a, &v)) continue;
      ++seen;
      // build_small: every landmark is seen from every keyframe.
      REQUIRE(v.fixed_obs == std::min(3, cap_n));
      REQUIRE(v.has_marginal == (cap_n < 3));  // overflow folded into the marginal prior
      REQUIRE(v.q.allFinite());
    }
    REQUIRE(seen == 3);
    // The fixed factors are part of the objective the solver minimises.
    REQUIRE(std::isfinite(on->window_cost(nullptr, nullptr)));
  }
}

TEST_CASE("marginalisation keeps information as priors", "[solver]") {
  FactorParams fp;
  auto s = std::make_unique<Solver>();
  SolverParams sp;
  sp.window_keyframes = 3;
  sp.fixed_observations = 0;  // every box into the marginal priors
  SmallProblem t;
  // Build with a wide window first to get the data, then replay online.
  build_small(s.get(), 3, 6, 3, Solver::Mode::kBatch, fp, &t);
  REQUIRE(s->window_size() == 6);
  auto on = std::make_unique<Solver>();
  REQUIRE(on->init(Solver::Mode::kOnline, sp, fp, s->intrinsics()) == Status::kOk);
  for (int a = 0; a < Solver::landmark_slots(); ++a) {
    LandmarkView v;
    if (s->landmark_view(a, &v)) REQUIRE(on->add_landmark(v.id, v.q, v.priors) == Status::kOk);
  }
  for (int k = 0; k < 6; ++k) {
    KeyframeView kv;
    REQUIRE(s->window_keyframe(k, &kv));
    REQUIRE(on->add_keyframe(kv.t_ns, kv.T, kv.odom, kv.odom_sqrt_info) == k);
    for (int j = 0; j < kv.num_obs; ++j) {
      ObservationView ov;
      REQUIRE(s->window_observation(k, j, &ov));
      REQUIRE(on->add_observation(k, ov.landmark, ov.box, ov.mask) == Status::kOk);
    }
    on->optimize();
  }
  REQUIRE(on->window_size() == 3);
  KeyframeView oldest;
  REQUIRE(on->window_keyframe(0, &oldest));
  REQUIRE(oldest.id == 3);
  REQUIRE(oldest.has_prior);
  REQUIRE_FALSE(oldest.has_odom);
  // Marginal prior information is not the gauge: it came from the chain.
  REQUIRE(oldest.prior_A.allFinite());
  REQUIRE((oldest.prior_A.transpose() * oldest.prior_A).trace() > 0.0);
  int with_marg = 0;
  for (int a = 0; a < Solver::landmark_slots(); ++a) {
    LandmarkView v;
    if (on->landmark_view(a, &v) && v.has_marginal) {
      ++with_marg;
      REQUIRE(v.marginal_A.allFinite());
      REQUIRE(v.marginal_b.allFinite());
      // Positive semi-definite information of rank >= 4 (at least one box).
      Eigen::SelfAdjointEigenSolver<Mat9> es(v.marginal_A.transpose() * v.marginal_A);
      int rank = 0;
      for (int i = 0; i < 9; ++i) rank += es.eigenvalues()(i) > 1e-9 * es.eigenvalues()(8);
      REQUIRE(rank >= 4);
    }
  }
  REQUIRE(with_marg >= 1);
  // Past poses stay queryable.
  Pose p0;
  REQUIRE(on->pose(0, &p0));
  REQUIRE(p0.allFinite());
}

TEST_CASE("capacities are reported, never crash", "[solver]") {
  FactorParams fp;
  const Intrinsics K = solverbench::scene_intrinsics();
  SolverParams sp;
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kBatch, sp, fp, K) == Status::kOk);
  const Mat6 W = Mat6::Identity();
  for (std::size_t k = 0; k < cap::kBatchKeyframes; ++k)
    REQUIRE(s->add_keyframe(static_cast<std::int64_t>(k), Pose{}, Pose{}, W) == static_cast<std::int64_t>(k));
  REQUIRE(s->add_keyframe(0, Pose{}, Pose{}, W) == -1);
  REQUIRE(s->counters().keyframes_refused == 1);

  // Landmarks: pruning when full, or refusal.
  Quadric q;
  q.t = Vec3(0, 0, 4);
  q.s = Vec3(0.3, 0.3, 0.3);
  for (std::size_t i = 0; i < cap::kMaxLandmarks; ++i) REQUIRE(s->add_landmark(static_cast<std::uint32_t>(i), q, {}) == Status::kOk);
  const Box b(300, 220, 340, 260);
  REQUIRE(s->add_observation(0, 5, b, BoxMask{}) == Status::kOk);
  REQUIRE(s->add_observation(0, 5, b, BoxMask{}) == Status::kInvalidInput);  // duplicate
  REQUIRE(s->add_landmark(1000, q, {}) == Status::kOk);                      // prunes the weakest
  REQUIRE(s->counters().landmarks_pruned == 1);
  REQUIRE(s->num_landmarks() == static_cast<int>(cap::kMaxLandmarks));
  Quadric tmp;
  REQUIRE(s->landmark(5, &tmp));   // the observed one survives
  REQUIRE_FALSE(s->landmark(0, &tmp));  // landmark 0 (unobserved, oldest) was pruned
  REQUIRE(s->add_landmark(1000, q, {}) == Status::kInvalidInput);  // duplicate id

  // Observations per keyframe.
  for (std::size_t i = 0; i < cap::kMaxObsPerKeyframe; ++i) {
    const Status st = s->add_observation(1, static_cast<std::uint32_t>(i + 1), b, BoxMask{});
    REQUIRE(st == Status::kOk);
  }
  REQUIRE(s->add_observation(1, 100, b, BoxMask{}) == Status::kCapacityExceeded);
  REQUIRE(s->add_observation(9999, 5, b, BoxMask{}) == Status::kNotFound);
  REQUIRE(s->add_observation(1, 77777, b, BoxMask{}) == Status::kNotFound);
  REQUIRE(s->counters().observations_refused == 4);

  SolverParams sp2;
  sp2.prune_when_full = false;
  auto s2 = std::make_unique<Solver>();
  REQUIRE(s2->init(Solver::Mode::kOnline, sp2, fp, K) == Status::kOk);
  for (std::size_t i = 0; i < cap::kMaxLandmarks; ++i) REQUIRE(s2->add_landmark(static_cast<std::uint32_t>(i), q, {}) == Status::kOk);
  REQUIRE(s2->add_landmark(9999, q, {}) == Status::kCapacityExceeded);
  REQUIRE(s2->counters().landmarks_refused == 1);
  REQUIRE(s2->remove_landmark(3) == Status::kOk);
  REQUIRE(s2->remove_landmark(3) == Status::kNotFound);
  REQUIRE(s2->add_landmark(9999, q, {}) == Status::kOk);
}

TEST_CASE("invalid input never enters the state", "[solver]") {
  FactorParams fp;
  auto s = std::make_unique<Solver>();
  SmallProblem t;
  build_small(s.get(), 2, 4, 3, Solver::Mode::kBatch, fp, &t);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Pose bad;
  bad.t.x() = nan;
  REQUIRE(s->add_keyframe(0, bad, Pose{}, Mat6::Identity()) == -1);
  REQUIRE(s->add_observation(0, 100, Box(nan, 1, 2, 3), BoxMask{}) == Status::kInvalidInput);
  REQUIRE(s->add_observation(0, 100, Box(10, 10, 5, 20), BoxMask{}) == Status::kInvalidInput);  // empty box
  Quadric qb;
  qb.s = Vec3(-1, 1, 1);
  REQUIRE(s->add_landmark(5000, qb, {}) == Status::kInvalidInput);
  LandmarkPriors pb;
  pb.use_size = true;
  pb.size_sigma = Vec3(0, 1, 1);
  REQUIRE(s->add_landmark(5001, t.true_quads[0], pb) == Status::kInvalidInput);
  const SolveReport rep = s->optimize();
  REQUIRE(std::isfinite(rep.final_cost));
  for (int k = 0; k < 4; ++k) {
    Pose p;
    REQUIRE(s->pose(k, &p));
    REQUIRE(p.allFinite());
  }
  REQUIRE(Solver().optimize().status == Status::kNotFound);  // not initialised
}

TEST_CASE("under-constrained landmark is reported, solve stays healthy", "[solver]") {
  FactorParams fp;
  auto s = std::make_unique<Solver>();
  SolverParams sp;
  sp.weak_sigma_rot = 1e6;  // effectively no prior
  sp.weak_sigma_trans = 1e6;
  sp.weak_sigma_size = 1e6;
  const Intrinsics K = solverbench::scene_intrinsics();
  REQUIRE(s->init(Solver::Mode::kBatch, sp, fp, K) == Status::kOk);
  const Pose T0 = solverbench::camera_pose(Vec3(0, 0, 1.4), M_PI / 2, 0);
  REQUIRE(s->add_keyframe(0, T0, Pose{}, Mat6::Identity()) == 0);
  Quadric q;
  q.t = Vec3(0, 4, 1.4);
  q.s = Vec3(0.3, 0.3, 0.4);
  REQUIRE(s->add_landmark(42, q, {}) == Status::kOk);  // no LLM priors
  Box b;
  REQUIRE(predict_box(T0, q, K, &b) == Status::kOk);
  b(0) += 3;
  REQUIRE(s->add_observation(0, 42, b, BoxMask{}) == Status::kOk);  // one view: 4 constraints on 9 dof
  const SolveReport rep = s->optimize();
  REQUIRE(rep.ill_conditioned_total == 1);
  REQUIRE(rep.ill_conditioned.size() == 1);
  REQUIRE(rep.ill_conditioned[0] == 42u);
  REQUIRE(std::isfinite(rep.final_cost));
  REQUIRE(rep.final_cost <= rep.initial_cost);
  Quadric out;
  REQUIRE(s->landmark(42, &out));
  REQUIRE(out.valid());
}

TEST_CASE("bit-identical results for identical inputs", "[solver]") {
  FactorParams fp;
  std::vector<double> runs[2];
  for (int run = 0; run < 2; ++run) {
    solverbench::SceneConfig cfg;
    cfg.num_objects = 10;
    solverbench::Scene scene(cfg);
    auto s = std::make_unique<Solver>();
    REQUIRE(s->init(Solver::Mode::kOnline, SolverParams{}, fp, scene.K()) == Status::kOk);
    std::array<solverbench::Observation, 64> obs;
    std::vector<bool> seen(cfg.num_objects, false);
    for (int f = 0; f < 60; ++f) {
      const Pose u = f > 0 ? scene.odometry(f) : Pose{};
      const std::int64_t id = s->add_keyframe(f, f == 0 ? scene.true_pose(0) : s->latest_pose() * u, u, scene.odometry_sqrt_info());
      const int n = scene.observe(f, &obs);
      for (int i = 0; i < n; ++i) {
        if (!seen[obs[i].object]) {
          seen[obs[i].object] = true;
          s->add_landmark(obs[i].object, scene.initial_guess(obs[i].object), scene.priors(obs[i].object, fp));
        }
        s->add_observation(id, obs[i].object, obs[i].box, obs[i].mask);
      }
      runs[run].push_back(s->optimize().final_cost);
      const Pose p = s->latest_pose();
      for (int i = 0; i < 9; ++i) runs[run].push_back(p.R(i));
      for (int i = 0; i < 3; ++i) runs[run].push_back(p.t(i));
    }
  }
  REQUIRE(runs[0].size() == runs[1].size());
  REQUIRE(std::memcmp(runs[0].data(), runs[1].data(), runs[0].size() * sizeof(double)) == 0);
}

namespace {
// Three exact keyframes on a 1 m baseline (exact odometry) and one landmark
// whose boxes are those of a quadric 0.5 m beside where the landmark starts:
// the only way for the boxes to act on the poses is through the coupling.
std::vector<Pose> maturity_problem(Solver* s, const SolverParams& sp, const FactorParams& fp, int obs_per_kf,
                                   bool hold = false) {
  const Intrinsics K = solverbench::scene_intrinsics();
  REQUIRE(s->init(Solver::Mode::kBatch, sp, fp, K) == Status::kOk);
  std::vector<Pose> T;
  for (int k = 0; k < 3; ++k) {
    const Vec3 c(-0.5 + 0.5 * k, 0, 1.4);
    const Vec3 d = Vec3(0, 4, 1.0) - c;
    T.push_back(solverbench::camera_pose(c, std::atan2(d.y(), d.x()), std::atan2(d.z(), d.head<2>().norm())));
    const Pose u = k > 0 ? T[k - 1].inverse() * T[k] : Pose{};
    REQUIRE(s->add_keyframe(1000 * k, T[k], u, Mat6::Identity() * 50.0) == k);
  }
  Quadric truth;
  truth.s = Vec3(0.3, 0.3, 0.4);
  truth.t = Vec3(0.5, 4.0, 1.0);
  Quadric q0 = truth;
  q0.t = Vec3(0.0, 4.0, 1.0);
  q0.s = Vec3(0.2, 0.2, 0.3);
  LandmarkPriors pr;
  pr.hold_poses = hold;
  REQUIRE(s->add_landmark(7, q0, pr) == Status::kOk);
  for (int k = 0; k < 3; ++k) {
    Box b;
    REQUIRE(predict_box(T[k], truth, K, &b) == Status::kOk);
    for (int r = 0; r < obs_per_kf; ++r) REQUIRE(s->add_observation(k, 7, b, BoxMask{}) == Status::kOk);
  }
  return T;
}
double max_pose_change(const Solver& s, const std::vector<Pose>& T) {
  double m = 0;
  for (int k = 0; k < 3; ++k) {
    Pose p;
    REQUIRE(s.pose(k, &p));
    m = std::fmax(m, (p.t - T[k].t).norm() + (p.R - T[k].R).norm());
  }
  return m;
}
}  // namespace

TEST_CASE("an immature landmark is solved with the poses held; a mature one couples", "[solver][maturity]") {
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  fp.box_pose_gate_chi2 = 1e300;
  SolverParams sp;
  sp.mature_min_observations = 5;  // 3 observations: immature
  sp.mature_min_parallax_deg = 0;
  auto s = std::make_unique<Solver>();
  const std::vector<Pose> T = maturity_problem(s.get(), sp, fp, 1);
  REQUIRE_FALSE(s->landmark_mature(7));
  const SolveReport rep = s->optimize();
  REQUIRE(rep.immature_landmarks == 1);
  REQUIRE(rep.accepted_steps > 0);
  Quadric q;
  REQUIRE(s->landmark(7, &q));
  REQUIRE((q.t - Vec3(0.5, 4.0, 1.0)).norm() < 0.05);  // the landmark still converges
  REQUIRE(max_pose_change(*s, T) < 1e-12);            // ... and the exact poses did not move
  // The same problem with a landmark that counts as mature moves the poses
  // (the gauge holds only the first: the pull of the early, wrong landmark
  // estimate reaches the others).
  sp.mature_min_observations = 1;
  auto s2 = std::make_unique<Solver>();
  const std::vector<Pose> T2 = maturity_problem(s2.get(), sp, fp, 1);
  REQUIRE(s2->landmark_mature(7));
  s2->optimize();
  REQUIRE(max_pose_change(*s2, T2) > 1e-6);
  // Parallax: with a required 30 degrees (the 1 m baseline at 4 m gives ~14)
  // the landmark stays immature however often it is seen.
  sp.mature_min_parallax_deg = 30;
  auto s3 = std::make_unique<Solver>();
  maturity_problem(s3.get(), sp, fp, 1);
  REQUIRE_FALSE(s3->landmark_mature(7));
  // A held landmark (LandmarkPriors::hold_poses: started from boxes cut by the
  // image border) never matures, however it is seen: the poses stay exact.
  sp.mature_min_observations = 1;
  sp.mature_min_parallax_deg = 0;
  auto s4 = std::make_unique<Solver>();
  const std::vector<Pose> T4 = maturity_problem(s4.get(), sp, fp, 1, true);
  Quadric q4;
  bool held = false;
  REQUIRE(s4->landmark(7, &q4, nullptr, &held));
  REQUIRE(held);
  REQUIRE(s2->landmark(7, &q4, nullptr, &held));
  REQUIRE_FALSE(held);
  s4->optimize();
  REQUIRE_FALSE(s4->landmark_mature(7));
  REQUIRE(max_pose_change(*s4, T4) < 1e-12);
}

TEST_CASE("a box far outside its chi^2 gate refines the landmark but not the pose", "[solver][gate]") {
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  SolverParams sp;
  sp.mature_min_observations = 1;
  sp.mature_min_parallax_deg = 0;
  auto s = std::make_unique<Solver>();
  fp.box_pose_gate_chi2 = 1e-9;  // every non-zero residual is gated
  const std::vector<Pose> T = maturity_problem(s.get(), sp, fp, 1);
  const SolveReport rep = s->optimize();
  REQUIRE(rep.accepted_steps > 0);
  REQUIRE(max_pose_change(*s, T) < 1e-12);
}

TEST_CASE("a weighted box scales its information, not its chi^2", "[factors][box]") {
  FactorParams fp;
  fp.box_kernel = RobustKernel::kHuber;  // the weight applies after the kernel
  fp.box_kernel_width = 1.0;
  const Intrinsics K = solverbench::scene_intrinsics();
  const Pose T = solverbench::camera_pose(Vec3(0, 0, 1.4), 1.5707963267948966, 0.0);
  Quadric q;
  q.s = Vec3(0.3, 0.3, 0.4);
  q.t = Vec3(0, 4, 1.3);
  Box b;
  REQUIRE(predict_box(T, q, K, &b) == Status::kOk);
  b += Box(9, -7, 12, 5);  // outside the kernel's quadratic zone
  BoxEval full, weighted;
  REQUIRE(eval_box(T, q, K, b, BoxMask{}, fp, &full) == Status::kOk);
  REQUIRE(eval_box(T, q, K, b, BoxMask{}, fp, &weighted, 0.25) == Status::kOk);
  REQUIRE(full.chi2 > 1.0);
  REQUIRE(weighted.chi2 == full.chi2);
  REQUIRE(weighted.cost == Approx(0.25 * full.cost).epsilon(1e-14));
  REQUIRE((weighted.r - 0.5 * full.r).norm() <= 1e-12 * full.r.norm());
  REQUIRE((weighted.J_x - 0.5 * full.J_x).norm() <= 1e-12 * full.J_x.norm());
  REQUIRE((weighted.J_q - 0.5 * full.J_q).norm() <= 1e-12 * full.J_q.norm());
}

namespace {
// Keyframes at the given camera centres, all looking at one landmark at
// (0, 4, 1), which every keyframe observes once.
std::unique_ptr<Solver> correlation_problem(const SolverParams& sp, const std::vector<Vec3>& centres) {
  const Intrinsics K = solverbench::scene_intrinsics();
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kOnline, sp, FactorParams{}, K) == Status::kOk);
  Quadric q;
  q.s = Vec3(0.3, 0.3, 0.4);
  q.t = Vec3(0, 4, 1);
  Pose prev;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const Vec3 d = q.t - centres[k];
    const Pose T = solverbench::camera_pose(centres[k], std::atan2(d.y(), d.x()), std::atan2(d.z(), d.head<2>().norm()));
    REQUIRE(s->add_keyframe(static_cast<std::int64_t>(1000 * k), T, k > 0 ? prev.inverse() * T : Pose{},
                            Mat6::Identity() * 50.0) == static_cast<std::int64_t>(k));
    if (k == 0) REQUIRE(s->add_landmark(7, q, LandmarkPriors{}) == Status::kOk);
    Box b;
    REQUIRE(predict_box(T, q, K, &b) == Status::kOk);
    REQUIRE(s->add_observation(static_cast<std::int64_t>(k), 7, b, BoxMask{}) == Status::kOk);
    prev = T;
  }
  return s;
}
// The AR(1) weight for the angle at (0, 4, 1) between two camera centres.
double expected_weight(const SolverParams& sp, const Vec3& a, const Vec3& b) {
  const Vec3 l(0, 4, 1);
  const double ang = std::acos((a - l).normalized().dot((b - l).normalized())) * 180.0 / 3.14159265358979323846;
  const double rho = sp.box_corr_rho0 * std::exp(-ang / sp.box_corr_angle_deg);
  return (1 - rho) / (1 + rho);
}
}  // namespace

TEST_CASE("boxes from nearly the same direction count as correlated", "[solver][correlation]") {
  SolverParams sp;
  sp.box_corr_angle_deg = 8.0;
  sp.box_corr_rho0 = 0.9;
  // Three views from one place, then one 1 m aside (14 deg at 4 m), then one
  // from the opposite side of the landmark.
  const std::vector<Vec3> c = {Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 8, 1)};
  auto s = correlation_problem(sp, c);
  double w[5];
  for (int k = 0; k < 5; ++k) REQUIRE(s->observation_weight(k, 7, &w[k]));
  REQUIRE(w[0] == 1.0);                                   // the first view is new information
  REQUIRE(w[1] == Approx((1 - 0.9) / (1 + 0.9)).epsilon(1e-12));  // the same view again: 0.053
  REQUIRE(w[2] == Approx(w[1]).epsilon(1e-12));
  REQUIRE(w[3] == Approx(expected_weight(sp, c[2], c[3])).epsilon(1e-9));
  REQUIRE(w[3] > 0.5);
  REQUIRE(w[4] == Approx(expected_weight(sp, c[3], c[4])).epsilon(1e-9));
  REQUIRE(w[4] > 0.999999);  // from the other side: independent
  REQUIRE_FALSE(s->observation_weight(5, 7, &w[0]));
  REQUIRE_FALSE(s->observation_weight(0, 8, &w[0]));
  // Off: every box counts fully.
  sp.box_corr_angle_deg = 0;
  auto s0 = correlation_problem(sp, c);
  for (int k = 0; k < 5; ++k) {
    REQUIRE(s0->observation_weight(k, 7, &w[k]));
    REQUIRE(w[k] == 1.0);
  }
  // rho0 must leave a positive weight.
  sp.box_corr_angle_deg = 8;
  sp.box_corr_rho0 = 1.0;
  Solver bad;
  REQUIRE(bad.init(Solver::Mode::kOnline, sp, FactorParams{}, solverbench::scene_intrinsics()) == Status::kInvalidInput);
}

namespace {
// The online solver's estimate of the box-error correlation after 150
// keyframes of a camera creeping 2 mm per keyframe past five landmarks, their
// boxes the true ones plus AR(1) noise of correlation rho per side.
double estimated_correlation(double rho, double prior_pairs = 200.0, bool hold = false) {
  const Intrinsics K = solverbench::scene_intrinsics();
  SolverParams sp;
  sp.box_corr_angle_deg = 8.0;
  sp.box_corr_estimate = true;
  sp.box_corr_rho0 = 0.5;
  sp.box_corr_prior_pairs = prior_pairs;
  FactorParams fp;
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kOnline, sp, fp, K) == Status::kOk);
  Rng rng(7);
  Quadric q[5];
  Vec4 noise[5];
  for (int i = 0; i < 5; ++i) {
    q[i].s = Vec3(0.2, 0.25, 0.3);
    q[i].t = Vec3(-1.0 + 0.5 * i, 3.0, 1.0 + 0.1 * i);
    for (int k = 0; k < 4; ++k) noise[i](k) = 6.0 * rng.normal();
  }
  Pose prev;
  for (int f = 0; f < 150; ++f) {
    const Pose T = solverbench::camera_pose(Vec3(0.002 * f, 0, 1.2), 1.5707963267948966, 0.0);
    const std::int64_t id = s->add_keyframe(1000 * f, T, f > 0 ? prev.inverse() * T : Pose{}, Mat6::Identity() * 1e4);
    REQUIRE(id == f);
    for (int i = 0; i < 5; ++i) {
      LandmarkPriors pr;
      pr.hold_poses = hold;
      if (f == 0) REQUIRE(s->add_landmark(static_cast<std::uint32_t>(i), q[i], pr) == Status::kOk);
      for (int k = 0; k < 4; ++k) noise[i](k) = rho * noise[i](k) + std::sqrt(1 - rho * rho) * 6.0 * rng.normal();
      Box b;
      REQUIRE(predict_box(T, q[i], K, &b) == Status::kOk);
      REQUIRE(s->add_observation(id, static_cast<std::uint32_t>(i), b + noise[i], BoxMask{}) == Status::kOk);
    }
    s->optimize();
    prev = T;
  }
  return s->box_correlation();
}
}  // namespace

TEST_CASE("the online solver estimates how correlated the boxes are", "[solver][correlation]") {
  const double c8 = estimated_correlation(0.8), c0 = estimated_correlation(0.0);
  // With the prior at 0.5 of 200 pairs. The estimate is biased upwards by
  // the landmark's own error, which both residuals of a pair share (without
  // the prior: 0.06 / 0.48 / 0.61 / 0.87 for 0 / 0.3 / 0.5 / 0.8).
  INFO("estimate for rho 0.8: " << c8 << ", for independent boxes: " << c0);
  REQUIRE(c8 > 0.7);
  REQUIRE(c8 < 0.9);
  REQUIRE(c0 < 0.25);
  // Held landmarks' residuals are their cut-start estimate's error, not the
  // detector's: they leave the estimate at its prior.
  REQUIRE(estimated_correlation(0.8, 200.0, true) == 0.5);
}

TEST_CASE("box sigma grows with the box side", "[factors][box]") {
  FactorParams p;
  p.sigma_px = 4.0;
  p.sigma_rel = 0.05;
  const Vec4 s = box_side_sigma(Box(0, 0, 200, 60), p);
  REQUIRE(s(0) == Approx(std::sqrt(16.0 + 100.0)));
  REQUIRE(s(2) == Approx(std::sqrt(16.0 + 100.0)));
  REQUIRE(s(1) == Approx(5.0));
  REQUIRE(s(3) == Approx(5.0));
  p.sigma_rel = 0;
  REQUIRE(box_side_sigma(Box(0, 0, 200, 60), p) == Vec4::Constant(4.0));
}

namespace {
/// A thin object (semi-axes `thin` across the view, 0.3, 0.3) seen by four
/// cameras on a short baseline, solved in batch with a weak size prior (the
/// boxes win) from the initial size s0: the smallest semi-axis it ends with.
double thin_object_smallest_axis(const SolverParams& sp, const LandmarkPriors& prior, double thin, const Vec3& s0) {
  FactorParams fp;
  fp.box_kernel = RobustKernel::kNone;
  const Intrinsics K = solverbench::scene_intrinsics();
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kBatch, sp, fp, K) == Status::kOk);
  Quadric truth;
  truth.s = Vec3(thin, 0.3, 0.3);
  truth.t = Vec3(0.0, 4.0, 1.0);
  std::vector<Pose> T;
  for (int k = 0; k < 4; ++k) {
    const Vec3 c(-0.2 + 0.13 * k, 0, 1.0);
    const Vec3 d = truth.t - c;
    T.push_back(solverbench::camera_pose(c, std::atan2(d.y(), d.x()), 0.0));
    const Pose u = k > 0 ? T[k - 1].inverse() * T[k] : Pose{};
    REQUIRE(s->add_keyframe(1000 * k, T[k], u, Mat6::Identity() * 1e4) == k);
  }
  LandmarkPriors pr = prior;
  pr.use_size = true;
  pr.size_sigma = Vec3(0.5, 0.5, 0.5);  // a weak prior: the boxes win
  Quadric q0 = truth;
  q0.s = s0;
  REQUIRE(s->add_landmark(1, q0, pr) == Status::kOk);
  for (int k = 0; k < 4; ++k) {
    Box b;
    REQUIRE(predict_box(T[k], truth, K, &b) == Status::kOk);
    REQUIRE(s->add_observation(k, 1, b, BoxMask{}) == Status::kOk);
  }
  s->optimize();
  Quadric q;
  REQUIRE(s->landmark(1, &q));
  return sorted3(q.s)(0);
}
}  // namespace

TEST_CASE("no step shrinks a semi-axis below the size floor of its prior", "[solver][size]") {
  // Boxes of a thin object (semi-axes 0.01 across the view, 0.3, 0.3)
  // against a weak size prior that expects a cube of 0.3: without the floor
  // the narrow boxes flatten the landmark to their width; with it the sorted
  // axes stay >= 0.25 of the prior's.
  for (double floor_ratio : {0.0, 0.25}) {
    SolverParams sp;
    sp.size_floor_ratio = floor_ratio;
    sp.max_iterations_batch = 100;
    LandmarkPriors pr;
    pr.s_hat_sorted = Vec3(0.3, 0.3, 0.3);
    const double smallest = thin_object_smallest_axis(sp, pr, 0.01, Vec3(0.3, 0.3, 0.3));
    INFO("floor " << floor_ratio << " smallest semi-axis " << smallest);
    if (floor_ratio == 0.0) REQUIRE(smallest < 0.25 * 0.3);  // the boxes flatten it
    else REQUIRE(smallest >= 0.25 * 0.3 - 1e-12);
  }
}

TEST_CASE("the size floor refers to the larger of the target and the class prior", "[solver][size]") {
  // The thin object of the test above, with the target s_hat pulled down by a
  // thin first view (s_hat = p s_alpha + (1 - p) s_o) and the initial estimate
  // that view's thin one: the floor must hold at 0.25 of the class prior
  // s_alpha from the first solve (issue 12, target 4). And where s_hat lies
  // above s_alpha, the floor stays at 0.25 of s_hat.
  struct Case {
    Vec3 s_hat, s_class;
    double bound;
  };
  const Case cases[] = {{Vec3(0.04, 0.3, 0.3), Vec3(0.3, 0.3, 0.3), 0.25 * 0.3},
                        {Vec3(0.3, 0.3, 0.3), Vec3(0.1, 0.3, 0.3), 0.25 * 0.3},
                        {Vec3(0.04, 0.3, 0.3), Vec3::Zero(), 0.25 * 0.04}};
  for (const Case& c : cases) {
    SolverParams sp;
    sp.max_iterations_batch = 100;
    LandmarkPriors pr;
    pr.s_hat_sorted = c.s_hat;
    pr.s_class = c.s_class;
    // Initially below every floor of the cases.
    const double smallest = thin_object_smallest_axis(sp, pr, 0.005, Vec3(0.008, 0.3, 0.3));
    INFO("s_hat " << c.s_hat.transpose() << " s_class " << c.s_class.transpose() << ": smallest semi-axis "
                  << smallest << ", bound " << c.bound);
    REQUIRE(smallest >= c.bound - 1e-12);
    REQUIRE(smallest < c.bound * 1.5);  // the boxes hold it at the floor
  }
  // A class prior that is not finite or negative is refused.
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kBatch, SolverParams{}, FactorParams{}, solverbench::scene_intrinsics()) ==
          Status::kOk);
  LandmarkPriors pr;
  pr.use_size = true;
  pr.s_hat_sorted = Vec3(0.3, 0.3, 0.3);
  pr.size_sigma = Vec3(0.5, 0.5, 0.5);
  pr.s_class = Vec3(-0.1, 0.3, 0.3);
  REQUIRE(s->add_landmark(1, Quadric{}, pr) == Status::kInvalidInput);
  pr.s_class = Vec3(std::nan(""), 0.3, 0.3);
  REQUIRE(s->add_landmark(1, Quadric{}, pr) == Status::kInvalidInput);
}

TEST_CASE("a landmark says whether its views determine it", "[solver][constrained]") {
  // Solver::landmark_constrained (map.csv's column `constrained`): depth or a
  // parallax of mature_min_parallax_deg; without either a monocular landmark's
  // range is the size prior's guess, and it stays out of the pose solve.
  const Intrinsics K = solverbench::scene_intrinsics();
  Quadric truth;
  truth.s = Vec3(0.2, 0.2, 0.2);
  truth.t = Vec3(0.0, 3.0, 1.0);
  struct Case {
    double baseline_m;  // the cameras' spread across the view
    bool centroid;      // a depth centroid with each box
    bool expect;
  };
  // 3 m away: 0.1 m of baseline is 1.9 degrees of parallax, 0.8 m 15 degrees.
  const Case cases[] = {{0.1, false, false}, {0.8, false, true}, {0.1, true, true}};
  for (const Case& c : cases) {
    auto s = std::make_unique<Solver>();
    REQUIRE(s->init(Solver::Mode::kBatch, SolverParams{}, FactorParams{}, K) == Status::kOk);
    LandmarkPriors pr;
    pr.use_size = true;
    pr.s_hat_sorted = truth.s;
    pr.size_sigma = 0.5 * truth.s;
    REQUIRE(s->add_landmark(1, truth, pr) == Status::kOk);
    REQUIRE_FALSE(s->landmark_constrained(1));
    REQUIRE_FALSE(s->landmark_constrained(2));  // unknown id
    Pose prev;
    for (int k = 0; k < 12; ++k) {
      const Vec3 cam(-0.5 * c.baseline_m + c.baseline_m * k / 11.0, 0, 1.0);
      const Vec3 d = truth.t - cam;
      const Pose T = solverbench::camera_pose(cam, std::atan2(d.y(), d.x()), 0.0);
      REQUIRE(s->add_keyframe(1000 * k, T, k > 0 ? prev.inverse() * T : Pose{}, Mat6::Identity() * 1e4) == k);
      prev = T;
      Box b;
      REQUIRE(predict_box(T, truth, K, &b) == Status::kOk);
      const Vec3 c_cam = T.inverse() * truth.t;
      REQUIRE(s->add_observation(k, 1, b, BoxMask{}, c.centroid ? &c_cam : nullptr, 0.05) == Status::kOk);
    }
    s->optimize();
    INFO("baseline " << c.baseline_m << " m, centroid " << c.centroid);
    CHECK(s->landmark_constrained(1) == c.expect);
    // The maturity rule asks for the same evidence (and 10 views): a landmark
    // that is not determined never acts on the poses.
    if (!c.expect) CHECK_FALSE(s->landmark_mature(1));
  }
}
