// `objslam synth drift`: a drifting odometry from a TUM trajectory (see
// synth.hpp and docs/SYNTH.md, "Drifting odometry"). The generated values go
// through the generator's deterministic numerics (Rng from the raw
// mt19937_64 output, det_exp, the scalar products of synth_detmath.hpp), so a
// seed gives the same bytes on x86-64 and aarch64.
#include <cstdio>

#include "objslam/sim/synth.hpp"
#include "objslam/sim/synth_detmath.hpp"

namespace objslam::sim::synth {

namespace {
constexpr std::uint64_t kDriftStream = 6;
}  // namespace

std::vector<TrajectoryRow> drift_trajectory(const std::vector<TimedPose>& gt, const DriftOptions& opt) {
  std::vector<TrajectoryRow> out;
  if (gt.empty()) return out;
  out.reserve(gt.size());
  Rng rng(stream_seed(opt.seed, kDriftStream));
  out.push_back(TrajectoryRow{gt[0].t_ns, gt[0].pose});
  for (std::size_t i = 1; i < gt.size(); ++i) {
    const Pose& prev = gt[i - 1].pose;
    // The step as the odometry source saw it: the ground truth's relative
    // motion, also across a gap in the ground truth (consecutive rows).
    const Pose rel = dm::compose(dm::inverse(prev), gt[i].pose);
    const double d = dm::norm(rel.t);
    // Draws in a fixed order, one per statement (never two in one expression).
    Vec3 nt, nr;
    // Noise per metre of the step, so that it does not depend on the rate of
    // the ground truth (fr2_desk's 100 Hz rows made a per-row noise a 7 cm,
    // 72 mrad random walk).
    for (int k = 0; k < 3; ++k) nt(k) = opt.noise_trans * d * rng.normal();
    for (int k = 0; k < 3; ++k) nr(k) = opt.noise_rot * d * rng.normal();
    // World up (z of the ground truth's frame) in the previous camera frame.
    const Vec3 up_c = dm::tmul(prev.R, Vec3(0, 0, 1));
    const double yaw = opt.yaw_per_m * d;
    Pose step;
    step.t = (1.0 + opt.scale) * rel.t + nt;
    step.R = dm::mul(dm::mul(det_exp(yaw * up_c), rel.R), det_exp(nr));
    Pose next = dm::compose(out.back().T_w_c, step);
    next.R = dm::orthonormalize(next.R);
    out.push_back(TrajectoryRow{gt[i].t_ns, next});
  }
  return out;
}

bool drift_file(const std::string& in, const std::string& out, const DriftOptions& opt, Diagnostics& diag,
                DriftSummary* summary) {
  Diagnostics read_diag;
  std::vector<TimedPose> gt;
  const bool read = read_tum_trajectory(in, gt, read_diag);
  // The reader reports malformed lines as warnings (skip and go on); here a
  // skipped line would silently change the odometry, so they are errors
  // unless asked otherwise. A repeated or out-of-order timestamp is not
  // malformed (real TUM ground truth has them: fr2_desk repeats one): the
  // reader keeps the first row, as the dataset loader and the ATE do, and it
  // stays a warning.
  bool bad = !read;
  for (const auto& d : read_diag.items()) {
    const bool ordering = d.message.rfind("duplicated timestamp", 0) == 0 ||
                          (d.message.rfind("timestamp ", 0) == 0 && d.message.find(" out of order ") != std::string::npos);
    if (d.level == Diagnostic::Level::kError || (!opt.skip_bad_lines && !ordering)) {
      const std::string hint = d.level == Diagnostic::Level::kWarning ? " (--skip-bad-lines to skip it)" : "";
      std::string msg = d.message;
      const std::string skipped = "; line skipped";
      if (msg.size() > skipped.size() && msg.compare(msg.size() - skipped.size(), skipped.size(), skipped) == 0)
        msg.erase(msg.size() - skipped.size());
      diag.error(d.file, d.line, msg + hint);
      bad = true;
    } else {
      diag.warning(d.file, d.line, d.message);
    }
  }
  if (bad) return false;
  if (gt.empty()) {
    diag.error(in, 0, "no poses (expected lines 'timestamp tx ty tz qx qy qz qw')");
    return false;
  }
  const std::vector<TrajectoryRow> odo = drift_trajectory(gt, opt);
  if (!write_trajectory(out, odo, diag)) return false;
  if (summary) {
    summary->poses = odo.size();
    summary->path_m = 0;
    for (std::size_t i = 1; i < gt.size(); ++i) summary->path_m += dm::norm(Vec3(gt[i].pose.t - gt[i - 1].pose.t));
    summary->end_error_m = dm::norm(Vec3(odo.back().T_w_c.t - gt.back().pose.t));
  }
  return true;
}

}  // namespace objslam::sim::synth
