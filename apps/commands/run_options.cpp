// The options of `objslam run` (and --param of `objslam bench paper`) on the
// shared parser (objslam/apps/commands.hpp).
#include <cmath>
#include <cstdio>
#include <string>

#include "objslam/apps/cli.hpp"
#include "objslam/apps/commands.hpp"
#include "objslam/core/params.hpp"

namespace objslam::apps {
namespace {

using sim::RunOptions;

/// --gravity x,y,z: the world's up direction, normalised.
bool parse_gravity(const std::string& v, RunOptions* opt, std::string* why) {
  double x, y, z;
  char tail;
  if (std::sscanf(v.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3 || !std::isfinite(x) || !std::isfinite(y) ||
      !std::isfinite(z) || Vec3(x, y, z).norm() < 1e-9)
    return *why = "must be x,y,z (the world's up direction, finite, non-zero)", false;
  opt->gravity_given = true;
  opt->gravity_up = Vec3(x, y, z).normalized();
  return true;
}

/// --odom-sigma T,R: constant odometry noise per frame.
bool parse_odom_sigma(const std::string& v, RunOptions* opt, std::string* why) {
  double t, r;
  char tail;
  if (std::sscanf(v.c_str(), "%lf,%lf%c", &t, &r, &tail) != 2 || !(t > 0) || !(r > 0) || !std::isfinite(t) ||
      !std::isfinite(r))
    return *why = "must be TRANS_M,ROT_RAD (positive)", false;
  opt->odom_sigma_trans = t;
  opt->odom_sigma_rot = r;
  opt->odom_sigma_given = true;
  return true;
}

std::string param_list_help() {
  const std::string indent = "                              ";
  std::string h, line = indent;
  for (std::size_t i = 0; i < param_count(); ++i) {
    const std::string n = std::string(" ") + param_name(i);
    if (line.size() + n.size() > 110) {
      h += line + "\n";
      line = indent;
    }
    line += n;
  }
  return h + line + "\n";
}

}  // namespace

void add_param_option(cli::Parser& p, std::vector<std::pair<std::string, double>>* params) {
  p.value("--param", [params](const std::string& kv, std::string* why) {
    const auto eq = kv.find('=');
    double x = 0;
    if (eq == std::string::npos || eq == 0 || !cli::parse_real(kv.substr(eq + 1), &x))
      return *why = "must be KEY=VALUE with a number (e.g. factor.k_s=0.5)", false;
    params->emplace_back(kv.substr(0, eq), x);
    return true;
  });
}

void add_run_options(cli::Parser& p, RunOptions* opt) {
  p.choice("--odometry", &opt->odometry,
           {{"gt", sim::OdometryInput::kGroundTruth}, {"file", sim::OdometryInput::kFile},
            {"vo", sim::OdometryInput::kVisual}})
      .choice("--association", &opt->association, {{"full", AssociationMode::kFull}, {"oracle", AssociationMode::kOracle}})
      .choice("--priors", &opt->priors,
              {{"full", PriorMode::kFull},
               {"none", PriorMode::kNone},
               {"size", PriorMode::kSize},
               {"orientation", PriorMode::kOrientation}})
      .text("--priors-table", &opt->priors_file)
      .choice("--solver", &opt->solve, {{"online", SolveMode::kOnline}, {"batch", SolveMode::kBatch}})
      .choice("--depth", &opt->depth, {{"on", true}, {"off", false}})
      .text("--camera", &opt->camera)
      .text("--detections", &opt->detections)
      .value("--every", cli::integer(&opt->every, 1, 100000, "must be a positive integer"))
      .value("--max-frames", cli::integer(&opt->max_frames, 0, 2147483647L, "must be >= 0"))
      .value("--gravity", [opt](const std::string& v, std::string* why) { return parse_gravity(v, opt, why); })
      .value("--odom-sigma", [opt](const std::string& v, std::string* why) { return parse_odom_sigma(v, opt, why); })
      .value("--seed",
             [opt](const std::string& v, std::string* why) {
               return cli::parse_u64(v, &opt->seed) || (*why = "must be an unsigned integer", false);
             })
      .flag("--strict", &opt->strict)
      .flag("--quiet", &opt->quiet);
  add_param_option(p, &opt->params);
}

std::string run_options_help() {
  return "  --odometry gt|file|vo        odometry source (default file: odometry.txt)\n"
         "  --association full|oracle    tracker + LSAP (default) or the detections' instance column\n"
         "  --priors full|none|size|orientation   prior factors used (default full)\n"
         "  --priors-table coco80|indoor|FILE     priors table (default coco80, built in)\n"
         "  --solver online|batch        sliding-window online solve (default) or one batch solve\n"
         "  --depth on|off               use depth images when present (default on)\n"
         "  --every N                    use every N-th frame (sparse regime)\n"
         "  --camera fr1|fr2|fr3|FILE    intrinsics when the folder has no camera.csv\n"
         "  --detections FILE            detections file (default DIR/detections.csv)\n"
         "  --gravity x,y,z              world up direction when there is no accelerometer/floor\n"
         "  --odom-sigma T,R             odometry noise per frame, metres and radians (default: 1 % of the\n"
         "                               motion and 0.01 rad/m, see docs/PIPELINE.md)\n"
         "  --seed N                     seed of the randomised parts (floor RANSAC)\n"
         "  --max-frames N               stop after N frames\n"
         "  --strict                     warnings (malformed lines, skipped frames) are fatal\n"
         "  --param KEY=VALUE            set a core parameter (repeatable; docs/PIPELINE.md), one of:\n" +
         param_list_help();
}

}  // namespace objslam::apps
