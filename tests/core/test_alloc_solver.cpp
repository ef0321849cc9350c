// Zero heap allocations after Solver::init: a few hundred online keyframes of
// a synthetic scene, with every per-frame solver call under a counting global
// operator new / malloc hook and Eigen's runtime malloc guard.
#define EIGEN_RUNTIME_NO_MALLOC 1
#include <catch2/catch.hpp>

#include <memory>

#include "objslam/core/solver/solver.hpp"
#include "objslam/solverbench/solver_scene.hpp"

#include "objslam/solverbench/alloc_hook.hpp"

using namespace objslam;

namespace {
struct Counting {
  Counting() {
    Eigen::internal::set_is_malloc_allowed(false);
    g_counting = true;
  }
  ~Counting() {
    g_counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
  }
};
}  // namespace

TEST_CASE("the counting hooks see allocations", "[alloc]") {
  const long n0 = g_news, m0 = g_mallocs;
  {
    g_counting = true;
    auto* p = new int(3);
    void* q = std::malloc(16);
    g_counting = false;
    delete p;
    std::free(q);
  }
  REQUIRE(g_news - n0 == 1);
#ifdef OBJSLAM_COUNT_MALLOC
  REQUIRE(g_mallocs - m0 >= 2);  // new's own malloc + the direct one
#else
  (void)m0;
#endif
}

TEST_CASE("online solver: zero heap allocations after init", "[alloc][solver]") {
  solverbench::SceneConfig cfg;
  cfg.num_objects = 12;
  cfg.seed = 3;
  solverbench::Scene scene(cfg);
  FactorParams fp;
  SolverParams sp;
  auto s = std::make_unique<Solver>();
  REQUIRE(s->init(Solver::Mode::kOnline, sp, fp, scene.K()) == Status::kOk);

  const int frames = 300;
  std::array<solverbench::Observation, 64> obs;
  std::array<bool, 64> seen{};
  std::array<Quadric, 64> init_q;
  std::array<LandmarkPriors, 64> pri;
  long news = 0, mallocs = 0;
  int solves_ok = 0, total_obs = 0, accepted = 0;
  double last_cost = 0;
  for (int f = 0; f < frames; ++f) {
    // Scene generation (not under test) outside the counted region.
    const Pose u = f > 0 ? scene.odometry(f) : Pose{};
    const int n = scene.observe(f, &obs);
    for (int i = 0; i < n; ++i) {
      const int o = static_cast<int>(obs[i].object);
      if (!seen[o]) {
        init_q[o] = scene.initial_guess(o);
        pri[o] = scene.priors(o, fp);
      }
    }
    const Mat6 W = scene.odometry_sqrt_info();
    const Pose T0 = scene.true_pose(0);
    const long n0 = g_news, m0 = g_mallocs;
    {
      Counting c;
      const Pose init = f == 0 ? T0 : s->latest_pose() * u;
      const std::int64_t id = s->add_keyframe(f, init, u, W);
      for (int i = 0; i < n; ++i) {
        const int o = static_cast<int>(obs[i].object);
        if (!seen[o]) {
          seen[o] = true;
          s->add_landmark(obs[i].object, init_q[o], pri[o]);
        }
        total_obs += s->add_observation(id, obs[i].object, obs[i].box, obs[i].mask) == Status::kOk;
      }
      const SolveReport r = s->optimize();
      solves_ok += r.status == Status::kOk;
      accepted += r.accepted_steps;
      last_cost = r.final_cost;
      Pose p;
      Quadric q;
      (void)s->pose(f, &p);
      (void)s->landmark(obs[0].object, &q);
    }
    news += g_news - n0;
    mallocs += g_mallocs - m0;
  }
  INFO("observations " << total_obs << ", accepted steps " << accepted << ", last cost " << last_cost);
  REQUIRE(solves_ok == frames);
  REQUIRE(total_obs > frames * 2);
  REQUIRE(accepted > frames);
  REQUIRE(s->counters().keyframes_marginalized == static_cast<std::uint64_t>(frames - sp.window_keyframes));
  REQUIRE(news == 0);
  REQUIRE(mallocs == 0);
}
