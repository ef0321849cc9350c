// `objslam priors prompt | check | eval` (the command's code, driven in-process).
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "objslam/apps/commands.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/sim/priors_check.hpp"
#include "objslam/sim/llm.hpp"
#include "objslam/sim/llm_eval.hpp"
#include "test_support.hpp"

using objslam::test::slurp;
using objslam::test::tmp_path;
using objslam::test::write_file;

namespace {

using Run = objslam::test::CommandRun;

Run run(std::vector<std::string> args) {
  args.insert(args.begin(), "priors");
  return objslam::test::run_captured(args, objslam::apps::priors_command);
}


const std::string kTable =
    "# test table\nobject,length,width,height,orientation\nchair,0.5,0.5,0.9,0\ndining table,1.6,0.9,0.75,1\n"
    "cup,0.09,0.09,0.1,2\n";

objslam::sim::ObjectRow box(const std::string& label, double dx, double dy, double dz,
                            const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  objslam::sim::ObjectRow o;
  o.label = label;
  o.d = objslam::Vec3(dx, dy, dz);
  o.q = q;
  return o;
}

}  // namespace

TEST_CASE("priors prompt prints the paper's prompt and the names", "[priors_cli]") {
  const std::string vf = tmp_path("vocab.txt");
  write_file(vf, "# classes of my detector\nchair\ndining table\n");
  const Run r = run({"prompt", "--vocab", vf});
  REQUIRE(r.code == 0);
  REQUIRE(r.out == std::string(objslam::sim::kPriorsPrompt) + "\n\nchair\ndining table\n");
  write_file(vf, "chair\nchair\n");
  const Run bad = run({"prompt", "--vocab", vf});
  REQUIRE(bad.code == 1);
  REQUIRE(bad.err == vf + ":2: error: duplicate name 'chair' (first on line 1)\n");
  REQUIRE(run({"prompt"}).code == 2);
  std::remove(vf.c_str());
}

TEST_CASE("priors check: exit 0 on a valid table, 1 with file:line for every problem", "[priors_cli]") {
  const std::string vf = tmp_path("vocab.txt"), af = tmp_path("answer.csv");
  write_file(vf, "chair\ndining table\ncup\n");
  write_file(af, kTable);
  Run r = run({"check", "--vocab", vf, af});
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(r.out == af + ": ok (3 objects)\n");
  write_file(af, "object,length,width,height,orientation\nchair,0.5,0.5,-1,0\ncup,0.09,0.09,0.1,7\n");
  r = run({"check", "--vocab", vf, af});
  REQUIRE(r.code == 1);
  REQUIRE(r.err == af + ":2: error: height '-1' must be > 0 metres\n" + af +
                       ":3: error: orientation '7' is not 0 (vertical), 1 (horizontal) or 2 (uncertain)\n" + af +
                       ": error: missing object 'dining table' (vocabulary line 2)\n" + af +
                       ": error: answer has 2 objects, the vocabulary has 3\n" + af + ": 4 problem(s)\n");
  // The shipped tables pass through the command as well.
  const std::string root = objslam::test::source_dir();
  for (const char* w : {"coco80", "indoor"}) {
    r = run({"check", "--vocab", root + "/core/data/vocab_" + w + ".txt", root + "/core/data/priors_" + w + ".csv"});
    INFO(r.err);
    REQUIRE(r.code == 0);
  }
  REQUIRE(run({"check", "--vocab", vf, tmp_path("absent.csv")}).code == 1);
  std::remove(vf.c_str());
  std::remove(af.c_str());
}

TEST_CASE("ground-truth orientation class of labelled boxes", "[priors_cli]") {
  using objslam::sim::gt_orientation_class;
  const double h = std::sqrt(0.5);
  REQUIRE(gt_orientation_class(box("a", 0.5, 0.5, 1.0)) == 0);
  REQUIRE(gt_orientation_class(box("a", 1.0, 0.5, 0.5)) == 1);
  REQUIRE(gt_orientation_class(box("a", 1.0, 0.9, 0.9)) == 2);  // within kExtentRatio
  // A box lying on its side: its x axis points up.
  REQUIRE(gt_orientation_class(box("a", 2.0, 0.5, 0.5, Eigen::Quaterniond(h, 0, h, 0))) == 0);
  // Yaw does not matter; a 45-degree tilt makes it uncertain.
  REQUIRE(gt_orientation_class(box("a", 2.0, 1.0, 0.7, Eigen::Quaterniond(h, 0, 0, h))) == 1);
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.25 * M_PI, objslam::Vec3::UnitX()));
  REQUIRE(gt_orientation_class(box("a", 0.5, 0.5, 2.0, tilt)) == 2);
  const Eigen::Quaterniond small(Eigen::AngleAxisd(0.1, objslam::Vec3::UnitX()));  // 5.7 deg
  REQUIRE(gt_orientation_class(box("a", 0.5, 0.5, 2.0, small)) == 0);
}

TEST_CASE("priors eval: MRE, volume share and orientation accuracies", "[priors_cli]") {
  const std::string pf = tmp_path("priors.csv"), gf = tmp_path("objects.csv"), jf = tmp_path("eval.json");
  write_file(pf, kTable);
  write_file(gf,
        "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n"
        "1,chair,0,0,0.5,0.5,0.5,1.0,1,0,0,0\n"
        "2,dining table,1,0,0.35,2.0,1.0,0.7,0.70710678,0,0,0.70710678\n"
        "3,cup,1,0,0.8,0.1,0.1,0.1,0.92387953,0.38268343,0,0\n"
        "4,chair,2,0,0.25,1.0,0.5,0.5,1,0,0,0\n"
        "5,dining table,3,0,0.45,1.0,0.9,0.9,1,0,0,0\n"
        "6,sofa,4,0,0.4,2.0,0.9,0.8,1,0,0,0\n");
  const Run r = run({"eval", "--priors", pf, "--gt", gf, "--json", jf});
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(r.err == gf + ":7: warning: no prior for label 'sofa'; object skipped\n");
  const auto j = nlohmann::json::parse(slurp(jf));
  // Expected values from the definitions (sorted dims on both sides).
  auto re = [](std::vector<double> p, std::vector<double> g) {
    std::sort(p.begin(), p.end());
    std::sort(g.begin(), g.end());
    double s = 0;
    for (int k = 0; k < 3; ++k) s += std::fabs(p[k] - g[k]) / g[k];
    return s / 3;
  };
  const double r1 = re({0.5, 0.5, 0.9}, {0.5, 0.5, 1.0});
  const double r2 = re({1.6, 0.9, 0.75}, {2.0, 1.0, 0.7});
  const double r3 = re({0.09, 0.09, 0.1}, {0.1, 0.1, 0.1});
  const double r4 = re({0.5, 0.5, 0.9}, {1.0, 0.5, 0.5});
  const double r5 = re({1.6, 0.9, 0.75}, {1.0, 0.9, 0.9});
  REQUIRE(j["objects"] == 5);
  REQUIRE(j["unmatched"] == 1);
  REQUIRE(j["mre"].get<double>() == Approx((r1 + r2 + r3 + r4 + r5) / 5).epsilon(1e-12));
  REQUIRE(j["mre_per_category"]["chair"]["n"] == 2);
  REQUIRE(j["mre_per_category"]["chair"]["mre"].get<double>() == Approx((r1 + r4) / 2).epsilon(1e-12));
  REQUIRE(j["mre_per_category"]["cup"]["mre"].get<double>() == Approx(r3).epsilon(1e-12));
  // Volumes exceeding the prior: table 2 (1.4 > 1.08), cup (0.001 > 0.00081),
  // chair 1 (0.25 > 0.225), chair 4 (0.25 > 0.225); not table 5 (0.81 < 1.08).
  REQUIRE(j["volume_exceed_share"].get<double>() == Approx(4.0 / 5.0).epsilon(1e-12));
  // GT classes: 0, 1, 2 (tilted), 1, 2 (close extents) vs priors 0, 1, 2, 0, 1.
  REQUIRE(j["orientation_accuracy_strict"].get<double>() == Approx(3.0 / 5.0).epsilon(1e-12));
  REQUIRE(j["orientation_accuracy_weighted"].get<double>() == Approx(3.5 / 5.0).epsilon(1e-12));
  REQUIRE(r.out.find("MRE of dimensions") != std::string::npos);
  // Nothing to evaluate -> exit 1.
  write_file(gf, "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n1,sofa,0,0,0,1,1,1,1,0,0,0\n");
  const Run none = run({"eval", "--priors", pf, "--gt", gf});
  REQUIRE(none.code == 1);
  REQUIRE(none.err.find("no object has a prior") != std::string::npos);
  std::remove(pf.c_str());
  std::remove(gf.c_str());
  std::remove(jf.c_str());
}
