// objslam-bench-system: per-frame time of the whole core path a robot runs
// each frame - front end (SORT, LSAP association, initialisation, life
// cycle) + online optimisation - on a generated office scene (30 objects,
// ~10 detections per frame, odometry with noise, monocular: landmarks from
// the class prior, then triangulated), over a long sequence. A benchmark
// program, not a test. Thread CPU time per frame (the machine is shared).
//
//   objslam-bench-system [--frames N] [--seed S] [--param KEY=VALUE] [--trace FILE]
//
// --trace writes one CSV row per frame (time, keyframe, the solve's size and
// iterations) to find where the per-frame cost comes from.
#include <time.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <string>
#include <memory>
#include <vector>

#include "bench_clock.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/core/params.hpp"
#include "objslam/core/pipeline/system.hpp"
#include "objslam/solverbench/alloc_hook.hpp"
#include "objslam/solverbench/solver_scene.hpp"

using namespace objslam;

namespace {
double thread_ms() { return bench::thread_cpu_ms(); }
double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size() - 1))];
}
const char* kLabels[] = {"chair", "potted plant", "suitcase", "tv", "couch", "bottle", "cup", "book"};

void usage(std::FILE* f) {
  std::fprintf(f, "usage: objslam-bench-system [--frames N] [--seed S] [--param KEY=VALUE ...] [--trace FILE]\n");
}

/// Reads the command line with the programs' one parser (apps/cli) into
/// *frames, *seed, sc->params and *trace_path; -1 to go on, else the exit code.
int parse_args(int argc, char** argv, int* frames, std::uint64_t* seed, SystemConfig* sc, std::string* trace_path) {
  cli::Parser p("objslam-bench-system");
  p.value("--frames", cli::integer(frames, 1, INT_MAX, "must be a positive integer"))
      .value("--seed",
             [seed](const std::string& v, std::string* why) {
               return cli::parse_u64(v, seed) || (*why = "must be a non-negative integer", false);
             })
      .text("--trace", trace_path)
      .value("--param", [sc](const std::string& kv, std::string* why) {  // KEY=VALUE, as objslam run --param
        const auto eq = kv.find('=');
        double x = 0;
        if (eq == std::string::npos || !cli::parse_real(kv.substr(eq + 1), &x) ||
            set_param(&sc->params, kv.substr(0, eq).c_str(), x) != Status::kOk)
          return *why = "must be KEY=VALUE with a known KEY and a number (objslam run --help lists them)", false;
        return true;
      });
  switch (p.parse(argc, argv)) {
    case cli::Parser::Result::kOk: return -1;
    case cli::Parser::Result::kHelp: usage(stdout); return 0;
    case cli::Parser::Result::kError: break;
  }
  p.print_error(stderr);
  usage(stderr);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 20000;
  std::uint64_t seed = 1;
  SystemConfig sc;
  std::string trace_path;
  const int parsed = parse_args(argc, argv, &frames, &seed, &sc, &trace_path);
  if (parsed >= 0) return parsed;
  solverbench::SceneConfig cfg;
  cfg.num_objects = 30;
  cfg.max_detections = 10;
  cfg.seed = seed;
  solverbench::Scene scene(cfg);

  sc.use_depth = false;
  sc.gravity_given = true;
  auto sys = std::make_unique<System>();
  if (sys->init(sc, scene.K(), nullptr) != Status::kOk) {
    std::fprintf(stderr, "init failed\n");
    return 1;
  }
  std::array<solverbench::Observation, 64> obs;
  std::vector<Detection> dets(64);
  std::vector<double> ms, ms_kf, ms_other;
  ms.reserve(static_cast<std::size_t>(frames));
  ms_kf.reserve(static_cast<std::size_t>(frames));
  ms_other.reserve(static_cast<std::size_t>(frames));
  Pose odom = scene.true_pose(0);
  long allocs = 0;
  FILE* trace = trace_path.empty() ? nullptr : std::fopen(trace_path.c_str(), "w");
  if (!trace_path.empty() && !trace) {
    std::fprintf(stderr, "objslam-bench-system: cannot write %s\n", trace_path.c_str());
    return 2;
  }
  if (trace) std::fprintf(trace, "frame,ms,keyframe,poses,landmarks,observations,iterations,immature\n");
  double dets_total = 0;
  bench::Fingerprint fingerprint;  // every frame's final cost and pose
  for (int f = 0; f < frames; ++f) {
    if (f > 0) odom = odom * scene.odometry(f);
    const int n = scene.observe(f, &obs);
    for (int k = 0; k < n; ++k) {
      dets[static_cast<std::size_t>(k)].box = obs[static_cast<std::size_t>(k)].box;
      dets[static_cast<std::size_t>(k)].label.set(kLabels[obs[static_cast<std::size_t>(k)].object % 8]);
      dets[static_cast<std::size_t>(k)].score = 0.9;
    }
    dets_total += n;
    SystemInput in;
    in.t_ns = static_cast<std::int64_t>(f) * 33'333'333LL;
    in.detections = dets.data();
    in.num_detections = static_cast<std::size_t>(n);
    in.odom_valid = true;
    in.odom_T_w_c = odom;
    in.odom_cov = Mat6::Identity() * 1e-6;
    g_news = 0;
    g_mallocs = 0;
    g_counting = true;
    const double t0 = thread_ms();
    sys->track_and_associate(in);
    const SolveReport rep = sys->optimize();
    const double t1 = thread_ms();
    g_counting = false;
    allocs += g_news + g_mallocs;
    ms.push_back(t1 - t0);
    const bool keyframe = sys->last_was_keyframe();
    const Pose T = sys->current_pose();
    fingerprint.add(&rep.final_cost, 1);
    fingerprint.add(T.R.data(), 9);
    fingerprint.add(T.t.data(), 3);
    (keyframe ? ms_kf : ms_other).push_back(t1 - t0);
    if (trace)
      std::fprintf(trace, "%d,%.4f,%d,%d,%d,%d,%d,%d\n", f, t1 - t0, keyframe ? 1 : 0, rep.poses,
                   rep.landmarks, rep.observations, rep.iterations, rep.immature_landmarks);
  }
  if (trace) std::fclose(trace);
  const std::size_t n10 = std::max<std::size_t>(1, ms.size() / 10);
  const std::vector<double> first(ms.begin(), ms.begin() + static_cast<long>(n10));
  const std::vector<double> last(ms.end() - static_cast<long>(n10), ms.end());
  std::printf("objslam-bench-system: %d frames, %.2f detections/frame, %zu landmarks, %llu keyframes\n", frames,
              dets_total / frames, sys->num_landmarks(), static_cast<unsigned long long>(sys->counters().keyframes));
  std::printf("per-frame (association + optimisation, thread CPU ms): p50 %.3f  p99 %.3f  max %.3f\n", pct(ms, 50),
              pct(ms, 99), *std::max_element(ms.begin(), ms.end()));
  // The overall p50 lies between these two when about half the frames are
  // keyframes (this scene's camera turns fast), so it is reported apart.
  std::printf("keyframes (solve): %zu, p50 %.3f p99 %.3f   other frames: %zu, p50 %.3f\n", ms_kf.size(),
              pct(ms_kf, 50), pct(ms_kf, 99), ms_other.size(), pct(ms_other, 50));
  std::printf("first 10%%: p50 %.3f p99 %.3f   last 10%%: p50 %.3f p99 %.3f   ratio p99 last/first %.2f\n",
              pct(first, 50), pct(first, 99), pct(last, 50), pct(last, 99), pct(last, 99) / pct(first, 99));
  std::printf("heap allocations after init: %ld\n", allocs);
  std::printf("result fingerprint (final costs, poses; bit-identical runs agree): %016llx\n",
              static_cast<unsigned long long>(fingerprint.h));
  std::printf("memory: %zu B allocated once at init (front end + solver state %zu B, solver buffers %zu B)\n",
              sys->footprint_bytes(), sys->footprint_bytes() - sys->solver().allocated_bytes(),
              sys->solver().allocated_bytes());
  return allocs == 0 ? 0 : 1;
}
