// objslam bench paper --out DIR [--quick] [--seeds N] [--frames-scale F] [--shared DIR]
// The paper's experiments (sim/bench/paper.cpp, run_paper_bench in
// experiment.hpp): report.md, CSVs and plots in DIR.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "objslam/platform/rgbd_odometry.hpp"
#include "objslam/sim/command.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/sim/runner.hpp"

namespace objslam::sim {
namespace {

/// <source>/../shared: the source root from this file's path (CMake compiles
/// it by absolute path), else ../shared relative to the working directory.
std::string default_shared_dir() {
  std::string f = __FILE__;
  const std::string tail = "/sim/app/cmd_bench.cpp";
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
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "objslam bench: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--quick") {
      opt.quick = true;
    } else if (a == "--no-real") {
      opt.shared_dir.clear();
    } else if (a == "--only-real") {
      opt.only_real = true;
    } else if (a == "--quiet") {
      opt.log = nullptr;
    } else if (a == "--param") {
      RunOptions ro;
      int consumed = 0;
      std::string err;
      if (!parse_run_option(argc, argv, i, ro, &consumed, err) || consumed < 2) {
        std::fprintf(stderr, "objslam bench: %s\n", err.empty() ? "--param needs KEY=VALUE" : err.c_str());
        return 2;
      }
      opt.params.insert(opt.params.end(), ro.params.begin(), ro.params.end());
      i += consumed - 1;
    } else if (a == "--out" || a == "--shared" || a == "--seeds" || a == "--frames-scale" || a == "--long-frames" ||
               a == "--real-seeds") {
      const char* v = value(a.c_str());
      if (!v) return 2;
      char* end = nullptr;
      if (a == "--out") {
        opt.out = v;
      } else if (a == "--shared") {
        opt.shared_dir = v;
      } else if (a == "--frames-scale") {
        opt.frames_scale = std::strtod(v, &end);
        if (*end || !(opt.frames_scale > 0) || opt.frames_scale > 100) {
          std::fprintf(stderr, "objslam bench: --frames-scale must be a number in (0, 100]\n");
          return 2;
        }
      } else {
        const long n = std::strtol(v, &end, 10);
        if (*end || n < 1 || n > 100000) {
          std::fprintf(stderr, "objslam bench: %s must be an integer in [1, 100000]\n", a.c_str());
          return 2;
        }
        (a == "--seeds" ? opt.seeds : a == "--real-seeds" ? opt.real_seeds : opt.long_frames) = static_cast<int>(n);
      }
    } else {
      std::fprintf(stderr, "objslam bench: unknown option '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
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
}  // namespace objslam::sim
