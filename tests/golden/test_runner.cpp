// objslam run (sim runner): bad input is reported with file and line and
// never loses outputs; option parsing; the outputs a run writes.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "objslam/apps/commands.hpp"
#include "objslam/core/params.hpp"
#include "objslam/sim/runner.hpp"
#include "test_support.hpp"

using objslam::test::slurp;
using objslam::test::write_file;

namespace {


/// Removed when the suite exits (tests/support).
std::string temp_dir() { return objslam::test::make_temp_dir("objslam_runner"); }

/// A copy of the tiny golden dataset (text files and depth) to corrupt.
std::string copy_dataset() {
  const std::string src = objslam::test::source_dir() + "/fixtures/golden/tiny-rgbd/dataset";
  const std::string dst = temp_dir() + "/ds";
  const std::string cmd = "cp -r '" + src + "' '" + dst + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return dst;
}

bool has_message(const objslam::sim::Diagnostics& d, const std::string& file_line, const std::string& text) {
  for (const auto& it : d.items())
    if (it.str().find(file_line) != std::string::npos && it.str().find(text) != std::string::npos) return true;
  return false;
}

/// The options of `objslam run` (apps/commands) parsed into o: the number of
/// arguments, -1 on an error (in err).
int parse(std::vector<std::string> args, objslam::sim::RunOptions& o, std::string& err) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  objslam::cli::Parser p("objslam run");
  objslam::apps::add_run_options(p, &o);
  const bool ok = p.parse(static_cast<int>(argv.size()), argv.data(), 0) == objslam::cli::Parser::Result::kOk;
  err = p.error();
  return ok ? static_cast<int>(args.size()) : -1;
}

}  // namespace

TEST_CASE("run writes every output of the format", "[runner]") {
  const std::string ds = copy_dataset(), out = temp_dir() + "/out";
  objslam::sim::RunOptions opt;
  objslam::sim::Diagnostics diag;
  objslam::sim::RunResult res;
  REQUIRE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));
  for (const char* f : {"map.csv", "trajectory.txt", "timing.csv", "map.ply", "summary.json", "map_history.csv"})
    REQUIRE(!slurp(out + "/" + f).empty());
  REQUIRE(slurp(out + "/map.csv").rfind("id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations", 0) == 0);
  REQUIRE(slurp(out + "/timing.csv").rfind("timestamp,odometry,detection,association,optimisation,total", 0) == 0);
  // One trajectory pose per processed frame.
  std::istringstream tr(slurp(out + "/trajectory.txt"));
  std::string line;
  std::size_t n = 0;
  while (std::getline(tr, line))
    if (!line.empty() && line[0] != '#') ++n;
  REQUIRE(n == res.frames);
  REQUIRE(slurp(out + "/summary.json").find("\"landmarks\": " + std::to_string(res.landmarks)) != std::string::npos);
  // Of them, those map.csv marks constrained = 0.
  std::size_t not_constrained = 0;
  for (const auto& r : res.map) not_constrained += r.constrained == 0 ? 1 : 0;
  REQUIRE(slurp(out + "/summary.json").find("\"landmarks_not_constrained\": " + std::to_string(not_constrained)) !=
          std::string::npos);
}

TEST_CASE("an invalid priors table stops the run with its file:line report", "[runner][priors]") {
  const std::string ds = copy_dataset(), out = temp_dir() + "/out";
  const std::string table = out + ".priors.csv";
  write_file(table, "object,length,width,height,orientation\ncup,0.1,0.1,0.1,0\nchair,-0.5,0.5,0.9,0\nbottle,0.1,0.1,0.3,7\n");
  objslam::sim::RunOptions opt;
  opt.priors_file = table;
  objslam::sim::Diagnostics diag;
  objslam::sim::RunResult res;
  REQUIRE_FALSE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));
  REQUIRE(res.error.find(table) != std::string::npos);
  REQUIRE(has_message(diag, table + ":3", ""));
  REQUIRE(has_message(diag, table + ":4", ""));
  REQUIRE(slurp(out + "/map.csv").empty());  // nothing ran
}

TEST_CASE("malformed detection lines are reported with file and line; --strict makes them fatal", "[runner][faults]") {
  const std::string ds = copy_dataset();
  std::string det = slurp(ds + "/detections.csv");
  // Line 3 gets a non-numeric score, and a NaN box line is appended.
  std::istringstream ss(det);
  std::string l, out_text;
  int ln = 0;
  while (std::getline(ss, l)) {
    ++ln;
    if (ln == 3) {
      auto p = l.find(',', l.find(',') + 1);
      l = l.substr(0, p) + ",high" + l.substr(l.find(',', p + 1));
    }
    out_text += l + "\n";
  }
  const int nan_line = ln + 1;
  out_text += "1000.000000,cup,0.9,nan,1,20,20\n";
  write_file(ds + "/detections.csv", out_text);

  objslam::sim::RunOptions opt;
  objslam::sim::Diagnostics diag;
  objslam::sim::RunResult res;
  const std::string out = temp_dir() + "/out";
  REQUIRE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));  // warnings only
  REQUIRE(has_message(diag, ds + "/detections.csv:3", ""));
  REQUIRE(has_message(diag, ds + "/detections.csv:" + std::to_string(nan_line), ""));
  REQUIRE(res.landmarks > 0);

  opt.strict = true;
  objslam::sim::Diagnostics diag2;
  const std::string out2 = temp_dir() + "/out";
  REQUIRE_FALSE(objslam::sim::run_dataset(ds, out2, opt, nullptr, nullptr, diag2, &res));
}

TEST_CASE("missing dataset and missing odometry are clear errors", "[runner][faults]") {
  objslam::sim::RunOptions opt;
  objslam::sim::Diagnostics diag;
  objslam::sim::RunResult res;
  REQUIRE_FALSE(objslam::sim::run_dataset("/nonexistent/objslam-ds", temp_dir() + "/o", opt, nullptr, nullptr, diag, &res));
  REQUIRE(diag.errors() > 0);
  REQUIRE(has_message(diag, "/nonexistent/objslam-ds", ""));

  const std::string ds = copy_dataset();
  REQUIRE(::unlink((ds + "/odometry.txt").c_str()) == 0);
  objslam::sim::Diagnostics d2;
  REQUIRE_FALSE(objslam::sim::run_dataset(ds, temp_dir() + "/o", opt, nullptr, nullptr, d2, &res));
  REQUIRE(has_message(d2, ds + "/odometry.txt", "--odometry file"));
  opt.odometry = objslam::sim::OdometryInput::kVisual;  // no visual odometry in an OpenCV-free runner
  REQUIRE_FALSE(objslam::sim::run_dataset(ds, temp_dir() + "/o", opt, nullptr, nullptr, d2, &res));
  REQUIRE(res.error.find("vo") != std::string::npos);
}

TEST_CASE("a failing run keeps the outputs of an earlier run intact", "[runner][faults]") {
  const std::string ds = copy_dataset(), out = temp_dir() + "/out";
  objslam::sim::RunOptions opt;
  objslam::sim::Diagnostics diag;
  objslam::sim::RunResult res;
  REQUIRE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));
  const std::string before = slurp(out + "/map.csv");
  REQUIRE(!before.empty());
  opt.priors_file = "/nonexistent/priors.csv";
  REQUIRE_FALSE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));
  REQUIRE(slurp(out + "/map.csv") == before);
}

TEST_CASE("run options are parsed and bad values rejected with a message", "[runner][options]") {
  objslam::sim::RunOptions o;
  std::string err;
  REQUIRE(parse({"--priors", "size"}, o, err) == 2);
  REQUIRE(o.priors == objslam::PriorMode::kSize);
  REQUIRE(parse({"--solver", "batch"}, o, err) == 2);
  REQUIRE(o.solve == objslam::SolveMode::kBatch);
  REQUIRE(parse({"--gravity", "0,0,2"}, o, err) == 2);
  REQUIRE(o.gravity_given);
  REQUIRE(o.gravity_up.isApprox(objslam::Vec3(0, 0, 1)));
  REQUIRE(parse({"--every", "5"}, o, err) == 2);
  REQUIRE(o.every == 5);
  REQUIRE(parse({"--every", "0"}, o, err) == -1);
  REQUIRE(err.find("--every") != std::string::npos);
  REQUIRE(parse({"--gravity", "0,0,nan"}, o, err) == -1);
  REQUIRE(parse({"--odometry", "imu"}, o, err) == -1);
  REQUIRE(parse({"--priors"}, o, err) == -1);
  REQUIRE(err.find("needs a value") != std::string::npos);
  REQUIRE(parse({"--odometry", "vo"}, o, err) == 2);
  REQUIRE(o.odometry == objslam::sim::OdometryInput::kVisual);
  REQUIRE(parse({"--not-an-option"}, o, err) == -1);
  REQUIRE(err.find("unknown option '--not-an-option'") != std::string::npos);
}

namespace {
// Rows of a TUM file without comments.
std::vector<std::string> tum_rows(const std::string& text) {
  std::vector<std::string> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') rows.push_back(line);
  return rows;
}
objslam::Vec3 position(const std::string& row) {
  std::istringstream in(row);
  double t = 0, x = 0, y = 0, z = 0;
  in >> t >> x >> y >> z;
  return objslam::Vec3(x, y, z);
}
}  // namespace

TEST_CASE("odometry that starts late and drops out: anchored, held, bridged, counted", "[runner][odometry]") {
  // Reference: the tiny sequence with its full odometry (30 frames).
  const std::string ref_ds = copy_dataset(), ref_out = temp_dir() + "/out";
  objslam::sim::RunOptions opt;
  objslam::sim::Diagnostics d0;
  objslam::sim::RunResult r0;
  REQUIRE(objslam::sim::run_dataset(ref_ds, ref_out, opt, nullptr, nullptr, d0, &r0));
  const std::vector<std::string> ref_traj = tum_rows(slurp(ref_out + "/trajectory.txt"));
  REQUIRE(ref_traj.size() == 30);
  // The same with odometry missing for the first 3 frames and frames 12..16.
  const std::string ds = copy_dataset(), out = temp_dir() + "/out";
  const std::vector<std::string> odo = tum_rows(slurp(ds + "/odometry.txt"));
  REQUIRE(odo.size() == 30);
  std::string cut;
  for (std::size_t i = 0; i < odo.size(); ++i)
    if (i >= 3 && !(i >= 12 && i <= 16)) cut += odo[i] + "\n";
  write_file(ds + "/odometry.txt", cut);
  objslam::sim::Diagnostics d1;
  objslam::sim::RunResult r1;
  REQUIRE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, d1, &r1));
  REQUIRE(r1.counters.frames_before_odometry == 3);
  REQUIRE(r1.counters.frames_held == 5);
  REQUIRE(r1.counters.odometry_gaps == 1);
  REQUIRE(r1.counters.gaps_bridged == 1);
  const std::string summary = slurp(out + "/summary.json");
  REQUIRE(summary.find("\"frames_held\": 5") != std::string::npos);
  REQUIRE(summary.find("\"gaps_bridged\": 1") != std::string::npos);
  // Frames without a pose of their own are not written.
  const std::vector<std::string> traj = tum_rows(slurp(out + "/trajectory.txt"));
  REQUIRE(traj.size() == 30 - 3 - 5);
  // The map is anchored at the first odometry (frame 3), and the pose after
  // the gap follows the odometry delta across it: it stays near the
  // reference run's pose of the same frame (the held pose was 5 frames of
  // motion behind, and the former prediction counted motion twice).
  REQUIRE(traj.front().substr(0, 12) == ref_traj[3].substr(0, 12));
  const std::size_t after = 12 - 3;  // row of frame 17 in the cut run
  REQUIRE(traj[after].substr(0, 12) == ref_traj[17].substr(0, 12));
  REQUIRE((position(traj[after]) - position(ref_traj[17])).norm() < 0.02);
  REQUIRE((position(ref_traj[17]) - position(ref_traj[11])).norm() > 0.03);  // the gap spans real motion
}

TEST_CASE("--param sets core parameters by name; unknown names and ill-typed values are refused", "[runner][options]") {
  objslam::sim::RunOptions o;
  std::string err;
  REQUIRE(parse({"--param", "factor.k_s=1.5"}, o, err) == 2);
  REQUIRE(parse({"--param", "solver.window_keyframes=8"}, o, err) == 2);
  REQUIRE(o.params.size() == 2);
  REQUIRE(parse({"--param", "factor.k_s"}, o, err) == -1);
  REQUIRE(parse({"--param", "factor.k_s=abc"}, o, err) == -1);
  REQUIRE(err.find("KEY=VALUE") != std::string::npos);
  objslam::Params p;
  REQUIRE(objslam::set_param(&p, "factor.k_s", 1.5) == objslam::Status::kOk);
  REQUIRE(p.factor.k_s == 1.5);
  REQUIRE(objslam::set_param(&p, "solver.window_keyframes", 8) == objslam::Status::kOk);
  REQUIRE(p.solver.window_keyframes == 8);
  REQUIRE(objslam::set_param(&p, "solver.objects_act_on_poses", 0) == objslam::Status::kOk);
  REQUIRE_FALSE(p.solver.objects_act_on_poses);
  REQUIRE(objslam::set_param(&p, "solver.window_keyframes", 2.5) == objslam::Status::kInvalidInput);
  REQUIRE(objslam::set_param(&p, "solver.marginalize", 2) == objslam::Status::kInvalidInput);
  REQUIRE(objslam::set_param(&p, "no.such", 1) == objslam::Status::kNotFound);
  for (std::size_t i = 0; i < objslam::param_count(); ++i) REQUIRE(objslam::param_name(i) != nullptr);
  // A run with an unknown parameter stops with the name in its error.
  const std::string ds = copy_dataset(), out = temp_dir() + "/out";
  objslam::sim::RunOptions bad;
  bad.params.emplace_back("factor.no_such", 1.0);
  objslam::sim::Diagnostics diag;
  objslam::sim::RunResult res;
  REQUIRE_FALSE(objslam::sim::run_dataset(ds, out, bad, nullptr, nullptr, diag, &res));
  REQUIRE(res.error.find("factor.no_such") != std::string::npos);
}

TEST_CASE("a track cut by the border in video starts after border_init_min_hits and restarts when whole",
          "[runner][frontend]") {
  // tiny-rgbd (30 Hz RGB-D) has an object that enters cut by the border and is seen whole later:
  // with the rule it starts cut and its first whole view restarts it in the solver (remove + add);
  // by default (0) neither happens.
  const std::string ds = copy_dataset();
  for (int wait : {0, 3}) {
    const std::string out = temp_dir() + "/out" + std::to_string(wait);
    objslam::sim::RunOptions opt;
    opt.params.emplace_back("frontend.border_init_min_hits", static_cast<double>(wait));
    objslam::sim::Diagnostics diag;
    objslam::sim::RunResult res;
    REQUIRE(objslam::sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));
    const std::string summary = slurp(out + "/summary.json");
    INFO(summary);
    const bool restarted = summary.find("\"landmarks_reinitialised\": 1") != std::string::npos;
    REQUIRE(restarted == (wait > 0));
    if (wait == 0) REQUIRE(summary.find("\"landmarks_reinitialised\": 0") != std::string::npos);
    const std::string map = slurp(out + "/map.csv");
    REQUIRE(map.find("nan") == std::string::npos);
    REQUIRE(map.find("inf") == std::string::npos);
    REQUIRE(res.landmarks >= 1);
  }
}
