// objslam bench paper --out DIR [--quick] [--seeds N] [--frames-scale F] [--shared DIR]
// The paper's experiments (sim/bench/paper.cpp, run_paper_bench in
// experiment.hpp): report.md, CSVs and plots in DIR.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "objslam/platform/rgbd_odometry.hpp"
#include "command.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::apps {
namespace {

using namespace objslam::sim;

/// <source>/../shared: the source root from this file's path (CMake compiles
/// it by absolute path), else ../shared relative to the working directory.
std::string default_shared_dir() {
  std::string f = __FILE__;
  const std::string tail = "/apps/objslam/cmd_bench.cpp";
  if (f.size() > tail.size() && f.compare(f.size() - tail.size(), tail.size(), tail) == 0 && f[0] == '/')
    return f.substr(0, f.size() - tail.size()) + "/../shared";
  return "../shared";
}

void usage() {
  std::printf(
      "usage: objslam bench paper [--out DIR] [--quick] [--seeds N] [--frames-scale F] [--shared DIR|--no-real]\n"
      "  --out DIR          output folder (default out/bench): report.md, *.csv, *.png, data/, runs/\n"
      "  --quick            smoke run: frames scale 0.2, 3 seeds, 600-frame latency run (~2 min)\n"
      "  --seeds N          Table III seeds (default 20; --quick 3)\n"
      "  --frames-scale F   scales every scene's frame count (default 1; --quick 0.2)\n"
      "  --long-frames N    frames of the long latency run (default 2400; --quick 600)\n"
      "  --shared DIR       real data root with data/tum_fr3_cabinet, data/tum_fr2_desk\n"
      "                     (default %s; absent: those runs are skipped)\n"
      "  --no-real          skip the real-data runs\n"
      "  --only-real        only the real-data runs (no Tables I-IV, long run, priors evaluation)\n"
      "  --real-seeds N     fr2_desk drifting-odometry seeds 1..N (default 5; --quick 1)\n"
      "  --param KEY=VALUE  a core parameter for every run (repeatable; objslam run --help lists them)\n"
      "  --quiet            no progress lines\n",
      default_shared_dir().c_str());
}

int cmd_bench(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "paper") {
    usage();
    return argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") ? 0 : 2;
  }
  PaperBenchOptions opt;
  opt.shared_dir = default_shared_dir();
  opt.log = stderr;
  const auto count = [](int* dst) { return cli::integer(dst, 1, 100000, "must be an integer in [1, 100000]"); };
  cli::Parser p("objslam bench");
  p.flag("--quick", &opt.quick)
      .flag("--no-real", [&opt] { opt.shared_dir.clear(); })
      .flag("--only-real", &opt.only_real)
      .flag("--quiet", [&opt] { opt.log = nullptr; })
      .text("--out", &opt.out)
      .text("--shared", &opt.shared_dir)
      .value("--frames-scale",
             cli::real(&opt.frames_scale, [](double x) { return x > 0 && x <= 100; }, "must be a number in (0, 100]"))
      .value("--seeds", count(&opt.seeds))
      .value("--real-seeds", count(&opt.real_seeds))
      .value("--long-frames", count(&opt.long_frames));
  add_param_option(p, &opt.params);
  const int parsed = p.parse_command(argc, argv, usage, 2);
  if (parsed >= 0) return parsed;
  platform::RgbdOdometry vo;
  opt.vo = &vo;
  Diagnostics diag;
  PaperBenchResult res;
  const bool ok = run_paper_bench(opt, diag, &res);
  diag.print(stderr);
  if (!res.report.empty()) std::printf("%s", res.report.c_str());
  std::printf("\nobjslam bench paper: %zu runs (%zu failed steps), %.0f s -> %s/report.md\n", res.runs, res.failed,
              res.wall_s, opt.out.c_str());
  return ok ? 0 : 1;
}

CommandRegistrar reg("bench", "`bench paper`: the paper's experiments (Tables I-IV, runtime, priors) -> report",
                     &cmd_bench);

}  // namespace
}  // namespace objslam::apps
