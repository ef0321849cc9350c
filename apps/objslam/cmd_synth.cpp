// `objslam synth`: write a synthetic RGB-D dataset (docs/SYNTH.md);
// `objslam synth drift`: a drifting odometry from a TUM trajectory.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "command.hpp"
#include "objslam/apps/cli.hpp"
#include "objslam/sim/image_io.hpp"
#include "objslam/sim/synth.hpp"
#if defined(OBJSLAM_HAVE_ROSBAG)
#include "objslam/sim/rosbag.hpp"
#endif

namespace {

namespace sy = objslam::sim::synth;
namespace cli = objslam::cli;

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

/// A number into *dst (>= 0 when non_negative); else why.
cli::ValueFn real(double* dst, bool non_negative) {
  return [=](const std::string& v, std::string* why) {
    double x = 0;
    if (!cli::parse_real(v, &x) || (non_negative && x < 0))
      return *why = std::string("needs a ") + (non_negative ? "non-negative " : "") + "number, got '" + v + "'", false;
    *dst = x;
    return true;
  };
}

/// --seed N into *dst.
cli::ValueFn seed(std::uint64_t* dst) {
  return [=](const std::string& v, std::string* why) {
    return cli::parse_u64(v, dst) || (*why = "needs a non-negative integer, got '" + v + "'", false);
  };
}

int run_drift(int argc, char** argv) {
  std::string in, out;
  sy::DriftOptions opt;
  bool quiet = false;
  cli::Parser p("objslam synth drift");
  p.text("--trajectory", &in)
      .text("--out", &out)
      .value("--scale",
             [&opt](const std::string& v, std::string* why) {
               double x = 0;
               if (!cli::parse_real(v, &x) || !(x > -1.0)) return *why = "must be a number > -1", false;
               opt.scale = x;
               return true;
             })
      .value("--yaw-per-m", real(&opt.yaw_per_m, false))
      .value("--noise-trans", real(&opt.noise_trans, true))
      .value("--noise-rot", real(&opt.noise_rot, true))
      .value("--seed", seed(&opt.seed))
      .flag("--skip-bad-lines", &opt.skip_bad_lines)
      .flag("--quiet", &quiet);
  const int parsed = p.parse_command(argc, argv, drift_usage);
  if (parsed >= 0) return parsed;
  if (in.empty() || out.empty()) {
    std::fprintf(stderr, "objslam synth drift: --trajectory F and --out F are required\n");
    drift_usage();
    return 2;
  }
  objslam::sim::Diagnostics diag;
  sy::DriftSummary sum;
  const bool ok = sy::drift_file(in, out, opt, diag, &sum);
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
      "  --bag FILE.bag      also the same sequence as a TUM-like ROS 1 bag (images, camera_info,\n"
      "                      /tf ground truth, /imu; detections stay in DIR/detections.csv; docs/ROS.md)\n"
      "  --quiet             no summary line\n");
}

/// What the command line asks of `objslam synth` (scenes, not drift).
struct SynthCommand {
  std::string scene = "office", out, depth_format = "png", shape, bag;
  std::uint64_t seed = 1;
  std::vector<std::pair<std::string, std::string>> sets;  ///< scene settings, in order
  bool images = true, quiet = false;
};

/// Parses the command line into *cmd; -1 to go on, else the exit code (--help: 0, bad usage: 2).
int parse_synth_command(int argc, char** argv, SynthCommand* cmd) {
  // --frames, --width, --height, --trajectory: scene settings, in order with --set.
  const auto setting = [cmd](const char* key) {
    return [cmd, key](const std::string& v, std::string*) {
      cmd->sets.push_back({key, v});
      return true;
    };
  };
  cli::Parser p("objslam synth");
  p.text("--scene", &cmd->scene)
      .value("--seed", seed(&cmd->seed))
      .text("--out", &cmd->out)
      .value("--frames", setting("frames"))
      .value("--width", setting("width"))
      .value("--height", setting("height"))
      .value("--trajectory", setting("trajectory"))
      .choice("--shape", &cmd->shape, {{"ellipsoid", "ellipsoid"}, {"box", "box"}, {"mixed", "mixed"}})
      .choice("--depth-format", &cmd->depth_format, {{"png", "png"}, {"pgm", "pgm"}})
      .value("--set",
             [cmd](const std::string& kv, std::string* why) {
               const std::size_t eq = kv.find('=');
               if (eq == std::string::npos) return *why = "must be KEY=VALUE, got '" + kv + "'", false;
               cmd->sets.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
               return true;
             })
      .text("--bag", &cmd->bag)
      .flag("--no-images", &cmd->images, false)
      .flag("--quiet", &cmd->quiet);
  const int parsed = p.parse_command(argc, argv, usage);
  if (parsed >= 0) return parsed;
  if (cmd->out.empty()) {
    std::fprintf(stderr, "objslam synth: --out DIR is required\n");
    usage();
    return 2;
  }
  if (!cmd->bag.empty() && !cmd->images) {
    std::fprintf(stderr, "objslam synth: --bag needs the images (not --no-images)\n");
    return 2;
  }
#if !defined(OBJSLAM_HAVE_ROSBAG)
  if (!cmd->bag.empty()) {
    std::fprintf(stderr, "objslam synth: --bag: this build has no ROS bag support (tools/setup.sh, then reconfigure)\n");
    return 1;
  }
#endif
  return -1;
}

/// The scene's spec: named or from a file, then the settings and --shape; -1 to
/// go on, else the exit code (after printing why).
int scene_spec(const SynthCommand& cmd, sy::SceneSpec* spec, objslam::sim::Diagnostics& diag) {
  if (!sy::named_scene(cmd.scene, spec)) {
    if (!sy::parse_scene_file(cmd.scene, spec, diag)) {
      diag.print();
      if (diag.items().empty()) std::fprintf(stderr, "objslam synth: unknown scene '%s'\n", cmd.scene.c_str());
      return 1;
    }
  }
  // Explicit width/height without explicit intrinsics: K scales with them.
  for (const auto& [k, v] : cmd.sets) {
    std::string err;
    if (!sy::apply_setting(spec, k, v, &err)) {
      std::fprintf(stderr, "objslam synth: %s\n", err.c_str());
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
  if (!sy::build_scene(spec, cmd.seed, &sc, diag)) {
    diag.print();
    return 1;
  }
  sy::WriteOptions opt;
  opt.images = cmd.images;
  opt.depth_pgm = cmd.depth_format == "pgm";
  if (!sy::write_dataset(sc, cmd.out, opt, diag)) {
    diag.print();
    return 1;
  }
#if defined(OBJSLAM_HAVE_ROSBAG)
  // The bag from the folder just written, so both hold the same numbers.
  objslam::sim::OpenCvImageLoader loader;
  if (!cmd.bag.empty() && !objslam::sim::write_tum_bag(cmd.out, cmd.bag, loader, diag)) {
    diag.print();
    return 1;
  }
#endif
  diag.print();  // warnings
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (!cmd.quiet)
    std::printf("synth: scene '%s' seed %llu: %zu objects, %zu frames %dx%d -> %s (%.1f s)\n", sc.spec.name.c_str(),
                static_cast<unsigned long long>(cmd.seed), sc.objects.size(), sc.gt.size(), sc.K.width, sc.K.height,
                cmd.out.c_str(), secs);
  if (!cmd.quiet && !cmd.bag.empty()) std::printf("synth: the same sequence as a bag -> %s\n", cmd.bag.c_str());
  return 0;
}

}  // namespace

static objslam::apps::CommandRegistrar reg("synth", "write a synthetic RGB-D dataset with ground truth", &run);
