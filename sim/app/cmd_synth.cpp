// `objslam synth`: write a synthetic RGB-D dataset (docs/SYNTH.md);
// `objslam synth drift`: a drifting odometry from a TUM trajectory.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "objslam/sim/command.hpp"
#include "objslam/sim/synth.hpp"

namespace {

namespace sy = objslam::sim::synth;

void drift_usage() {
  std::printf(
      "usage: objslam synth drift --trajectory groundtruth.txt --out odometry.txt [options]\n"
      "  Composes the trajectory's frame-to-frame motions (consecutive rows, gaps\n"
      "  included) from its first pose, each step's translation scaled by 1 + scale,\n"
      "  plus a yaw about world z of yaw-per-m x step length and Gaussian noise\n"
      "  (docs/SYNTH.md, \"Drifting odometry\"). Output: TUM, same timestamps.\n"
      "  --trajectory F      input TUM trajectory (timestamp tx ty tz qx qy qz qw)\n"
      "  --out F             output TUM trajectory (written atomically)\n"
      "  --scale S           relative translation error per step (default 0.02)\n"
      "  --yaw-per-m K       rad of yaw drift per metre travelled (default 0.02)\n"
      "  --noise-trans F     translation noise per axis, fraction of the step length (default 0.005)\n"
      "  --noise-rot R       rotation noise per axis, rad per metre of the step (default 0.005)\n"
      "  --seed N            noise seed (default 1)\n"
      "  --skip-bad-lines    malformed input lines are warnings and skipped (default: errors)\n"
      "  --quiet             no summary line\n");
}

bool parse_real(const char* v, double* out) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (!*v || *end || !std::isfinite(x)) return false;
  *out = x;
  return true;
}

int run_drift(int argc, char** argv) {
  std::string in, out;
  sy::DriftOptions opt;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "synth drift: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    auto real = [&](const char* what, double* dst, bool non_negative) {
      const char* v = next(what);
      if (!parse_real(v, dst) || (non_negative && *dst < 0)) {
        std::fprintf(stderr, "synth drift: %s needs a %snumber, got '%s'\n", what, non_negative ? "non-negative " : "",
                     v);
        std::exit(2);
      }
    };
    if (a == "--help" || a == "-h") {
      drift_usage();
      return 0;
    } else if (a == "--trajectory") {
      in = next("--trajectory");
    } else if (a == "--out") {
      out = next("--out");
    } else if (a == "--scale") {
      real("--scale", &opt.scale, false);
      if (!(opt.scale > -1.0)) {
        std::fprintf(stderr, "synth drift: --scale must be > -1\n");
        return 2;
      }
    } else if (a == "--yaw-per-m") {
      real("--yaw-per-m", &opt.yaw_per_m, false);
    } else if (a == "--noise-trans") {
      real("--noise-trans", &opt.noise_trans, true);
    } else if (a == "--noise-rot") {
      real("--noise-rot", &opt.noise_rot, true);
    } else if (a == "--seed") {
      const char* v = next("--seed");
      char* end = nullptr;
      opt.seed = std::strtoull(v, &end, 10);
      if (!*v || *end || *v == '-') {
        std::fprintf(stderr, "synth drift: --seed needs a non-negative integer, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--skip-bad-lines") {
      opt.skip_bad_lines = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      std::fprintf(stderr, "synth drift: unknown option '%s'\n", a.c_str());
      drift_usage();
      return 2;
    }
  }
  if (in.empty() || out.empty()) {
    std::fprintf(stderr, "synth drift: --trajectory F and --out F are required\n");
    drift_usage();
    return 2;
  }
  objslam::sim::Diagnostics diag;
  sy::DriftSummary sum;
  const bool ok = sy::drift_file(in, out, opt, &diag, &sum);
  diag.print();
  if (!ok) return 1;
  if (!quiet)
    std::printf("synth drift: %zu poses, %.3f m of path, scale %g, yaw %g rad/m, noise %g m / %g rad, seed %llu: "
                "last pose %.3f m off -> %s\n",
                sum.poses, sum.path_m, opt.scale, opt.yaw_per_m, opt.noise_trans, opt.noise_rot,
                static_cast<unsigned long long>(opt.seed), sum.end_error_m, out.c_str());
  return 0;
}

void usage() {
  std::printf(
      "usage: objslam synth [--scene NAME|FILE] [--seed N] --out DIR [options]\n"
      "       objslam synth drift --trajectory F --out F [options]  (drifting odometry; drift --help)\n"
      "  --scene NAME|FILE   named scene (default office) or a .scene file\n");
  std::printf("                      named:");
  for (const auto& n : sy::scene_names()) std::printf(" %s", n.c_str());
  std::printf(
      "\n  --seed N            random seed (default 1)\n"
      "  --out DIR           output folder (created)\n"
      "  --frames N          number of frames\n"
      "  --width W --height H  image size (intrinsics scale with it)\n"
      "  --trajectory T      walk | orbit | tum:PATH/groundtruth.txt\n"
      "  --shape S           ellipsoid | box | mixed (objects' shape; default: scene's)\n"
      "  --depth-format F    png (default) | pgm (16-bit big-endian)\n"
      "  --set KEY=VALUE     any scene setting (see docs/SYNTH.md), repeatable\n"
      "  --no-images         text files only (no rgb/, depth/, rgb.txt, depth.txt)\n"
      "  --quiet             no summary line\n");
}

/// What the command line asks of `objslam synth` (scenes, not drift).
struct SynthCommand {
  std::string scene = "office", out, depth_format = "png", shape;
  std::uint64_t seed = 1;
  std::vector<std::pair<std::string, std::string>> sets;  ///< scene settings, in order
  bool images = true, quiet = false;
};

/// Parses the command line into *cmd; -1 to go on, else the exit code (--help: 0, bad usage: 2).
int parse_synth_command(int argc, char** argv, SynthCommand* cmd) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "synth: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--scene") {
      cmd->scene = next("--scene");
    } else if (a == "--seed") {
      const char* v = next("--seed");
      char* end = nullptr;
      cmd->seed = std::strtoull(v, &end, 10);
      if (!*v || *end) {
        std::fprintf(stderr, "synth: --seed needs a non-negative integer, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--out") {
      cmd->out = next("--out");
    } else if (a == "--frames") {
      cmd->sets.push_back({"frames", next("--frames")});
    } else if (a == "--width") {
      cmd->sets.push_back({"width", next("--width")});
    } else if (a == "--height") {
      cmd->sets.push_back({"height", next("--height")});
    } else if (a == "--trajectory") {
      cmd->sets.push_back({"trajectory", next("--trajectory")});
    } else if (a == "--shape") {
      cmd->shape = next("--shape");
      if (cmd->shape != "ellipsoid" && cmd->shape != "box" && cmd->shape != "mixed") {
        std::fprintf(stderr, "synth: --shape ellipsoid | box | mixed\n");
        return 2;
      }
    } else if (a == "--depth-format") {
      cmd->depth_format = next("--depth-format");
      if (cmd->depth_format != "png" && cmd->depth_format != "pgm") {
        std::fprintf(stderr, "synth: --depth-format png | pgm\n");
        return 2;
      }
    } else if (a == "--set") {
      const std::string kv = next("--set");
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "synth: --set KEY=VALUE, got '%s'\n", kv.c_str());
        return 2;
      }
      cmd->sets.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
    } else if (a == "--no-images") {
      cmd->images = false;
    } else if (a == "--quiet") {
      cmd->quiet = true;
    } else {
      std::fprintf(stderr, "synth: unknown option '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (cmd->out.empty()) {
    std::fprintf(stderr, "synth: --out DIR is required\n");
    usage();
    return 2;
  }
  return -1;
}

/// The scene's spec: named or from a file, then the settings and --shape; -1 to
/// go on, else the exit code (after printing why).
int scene_spec(const SynthCommand& cmd, sy::SceneSpec* spec, objslam::sim::Diagnostics& diag) {
  if (!sy::named_scene(cmd.scene, spec)) {
    if (!sy::parse_scene_file(cmd.scene, spec, &diag)) {
      diag.print();
      if (diag.items().empty()) std::fprintf(stderr, "synth: unknown scene '%s'\n", cmd.scene.c_str());
      return 1;
    }
  }
  // Explicit width/height without explicit intrinsics: K scales with them.
  for (const auto& [k, v] : cmd.sets) {
    std::string err;
    if (!sy::apply_setting(spec, k, v, &err)) {
      std::fprintf(stderr, "synth: %s\n", err.c_str());
      return 2;
    }
  }
  const std::string& shape = cmd.shape;
  if (shape == "box") spec->box_fraction = 1.0;
  if (shape == "ellipsoid") spec->box_fraction = 0.0, spec->desks_as_boxes = false;
  if (shape == "mixed") spec->box_fraction = 0.5;
  if (shape == "ellipsoid" || shape == "box")
    for (auto& o : spec->fixed_objects) o.shape = shape == "box" ? sy::Shape::kBox : sy::Shape::kEllipsoid;
  return -1;
}

int run(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "drift") == 0) return run_drift(argc - 1, argv + 1);
  SynthCommand cmd;
  const int parsed = parse_synth_command(argc, argv, &cmd);
  if (parsed >= 0) return parsed;
  objslam::sim::Diagnostics diag;
  sy::SceneSpec spec;
  const int specified = scene_spec(cmd, &spec, diag);
  if (specified >= 0) return specified;

  const auto t_start = std::chrono::steady_clock::now();
  sy::Scene sc;
  if (!sy::build_scene(spec, cmd.seed, &sc, &diag)) {
    diag.print();
    return 1;
  }
  sy::WriteOptions opt;
  opt.images = cmd.images;
  opt.depth_pgm = cmd.depth_format == "pgm";
  if (!sy::write_dataset(sc, cmd.out, opt, &diag)) {
    diag.print();
    return 1;
  }
  diag.print();  // warnings
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (!cmd.quiet)
    std::printf("synth: scene '%s' seed %llu: %zu objects, %zu frames %dx%d -> %s (%.1f s)\n", sc.spec.name.c_str(),
                static_cast<unsigned long long>(cmd.seed), sc.objects.size(), sc.gt.size(), sc.K.width, sc.K.height,
                cmd.out.c_str(), secs);
  return 0;
}

}  // namespace

static objslam::sim::CommandRegistrar reg("synth", "write a synthetic RGB-D dataset with ground truth", &run);
