// The bag through the `objslam` program (OBJSLAM_EXE, from CMake): `objslam
// synth --bag` writes the folder and the bag, `objslam run --bag` gives the
// folder run's map.csv and trajectory.txt byte for byte and writes the /tf
// ground truth as groundtruth.txt, which `objslam eval` reads; usage
// mistakes and a bad bag exit non-zero with one clear line.
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "io_test_util.hpp"

using objslam::test_io::TempDir;

namespace {

/// Runs the objslam program with `args`, stdout and stderr to `log`; the exit status.
int run_objslam(const std::string& args, const std::string& log) {
  const int r = std::system((std::string("'") + OBJSLAM_EXE + "' " + args + " > '" + log + "' 2>&1").c_str());
  return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
}

}  // namespace

TEST_CASE("objslam run --bag gives the map of objslam run --dataset on the same sequence") {
  TempDir dir;
  const std::string ds = dir.file("ds"), bag = dir.file("ds.bag");
  REQUIRE(run_objslam("synth --scene tiny --seed 5 --frames 24 --quiet --out '" + ds + "' --bag '" + bag + "'",
                  dir.file("synth.log")) == 0);
  REQUIRE(run_objslam("run --dataset '" + ds + "' --odometry gt --quiet --out '" + dir.file("folder") + "'",
                  dir.file("folder.log")) == 0);
  const int status = run_objslam("run --bag '" + bag + "' --detections '" + ds + "/detections.csv' --odometry gt --quiet --out '" +
                                 dir.file("bag") + "'",
                             dir.file("bag.log"));
  INFO(dir.read("bag.log"));
  REQUIRE(status == 0);
  const std::string map = dir.read("bag/map.csv");
  CHECK(std::count(map.begin(), map.end(), '\n') >= 3);  // header + at least two landmarks
  CHECK(map == dir.read("folder/map.csv"));
  CHECK(dir.read("bag/trajectory.txt") == dir.read("folder/trajectory.txt"));

  // The /tf ground truth for eval: with ground-truth odometry the ATE is 0 (to rounding).
  CHECK(dir.read("bag/groundtruth.txt").find("# timestamp tx ty tz qx qy qz qw") == 0);
  REQUIRE(run_objslam("eval --run '" + dir.file("bag") + "' --dataset '" + dir.file("bag") + "' --json '" +
                      dir.file("eval.json") + "' --quiet",
                  dir.file("eval.log")) == 0);
  const std::string eval = dir.read("eval.json");
  const std::size_t ate = eval.find("\"ate_rmse_m\": ");
  REQUIRE(ate != std::string::npos);
  CHECK(std::stod(eval.substr(ate + 14)) < 1e-9);

  // A bag has neither detections nor odometry.txt of its own; a cut bag is an error.
  CHECK(run_objslam("run --bag '" + bag + "' --odometry gt --out '" + dir.file("x") + "'", dir.file("x.log")) == 2);
  CHECK(dir.read("x.log").find("a TUM bag has no detections") != std::string::npos);
  CHECK(run_objslam("run --bag '" + bag + "' --detections '" + ds + "/detections.csv' --out '" + dir.file("x") + "'",
                dir.file("x.log")) == 2);
  CHECK(dir.read("x.log").find("a bag has no odometry.txt") != std::string::npos);
  const std::string bytes = dir.read("ds.bag");
  dir.write("cut.bag", bytes.substr(0, bytes.size() / 2));
  CHECK(run_objslam("run --bag '" + dir.file("cut.bag") + "' --detections '" + ds + "/detections.csv' --odometry gt --out '" +
                    dir.file("x") + "'",
                dir.file("x.log")) == 1);
  CHECK(dir.read("x.log").find(dir.file("cut.bag") + ": error: ") != std::string::npos);
}
