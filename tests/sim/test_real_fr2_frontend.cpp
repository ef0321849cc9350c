// Issue 13 on real detections: fr2_desk (OA-SLAM's YOLOv5 boxes, 2965 frames, monocular,
// ground-truth odometry, priors full) must map 22-36 confirmed landmarks (the paper counts 29
// objects), each within 4 m of the nearest camera position, none of a class detected in fewer
// than 1 % of the frames unless seen in at least 10. Before the evidence rule and duplicate
// merging (06d1b81) the map held 57, with a 'giraffe' of 3 detections 14.5 m from the path.
// Issue 12 on the same run: the ground-truth trajectory comes out within 1 cm (ATE RMSE after
// alignment): the objects must not pull a correct trajectory away (0.022 m before the
// correlation weight of the boxes, SolverParams::box_corr_*). Skips cleanly without ../shared.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <string>

#include "objslam/io/ate.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/runner.hpp"
#include "test_support.hpp"

using namespace objslam;

TEST_CASE("fr2_desk real detections: one landmark per object, no junk landmarks", "[real][frontend]") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string src = test::shared_dir() + "/data/tum_fr2_desk";
  const std::string dir = test::make_temp_dir("objslam_fr2fe");  // removed at exit
  const std::string ds = dir + "/ds", out = dir + "/out";
  REQUIRE(std::system(("mkdir -p '" + ds + "' && cp '" + src + "/groundtruth.txt' '" + ds + "/'").c_str()) == 0);

  sim::ImportOptions io;
  io.image_width = 640;  // TUM fr2 images: boxes clipped as `objslam import oaslam --camera fr2` does
  io.image_height = 480;
  std::vector<sim::DetectionRow> rows;
  sim::Diagnostics diag;
  REQUIRE(sim::import_oaslam(src + "/detections_yolov5_oaslam.json", io, rows, diag));
  REQUIRE(sim::write_detections_csv(ds + "/detections.csv", rows, diag));

  sim::RunOptions opt;
  opt.odometry = objslam::sim::OdometryInput::kGroundTruth;
  opt.camera = "fr2";
  opt.depth = false;
  opt.gravity_given = true;
  opt.gravity_up = Vec3(0, 0, 1);
  opt.priors = PriorMode::kFull;
  opt.quiet = true;
  opt.write_history = false;
  opt.checkpoint_frames = 0;
  sim::RunResult res;
  REQUIRE(sim::run_dataset(ds, out, opt, nullptr, nullptr, diag, &res));

  // Share of frames in which each class was detected.
  std::map<std::string, std::set<std::int64_t>> class_frames;
  std::set<std::int64_t> frames;
  for (const auto& r : rows) {
    class_frames[r.label].insert(r.t_ns);
    frames.insert(r.t_ns);
  }
  std::map<std::string, int> per_class;
  for (const auto& m : res.map) {
    ++per_class[m.label];
    double nearest = 1e9;
    for (const auto& t : res.trajectory) nearest = std::min(nearest, (t.T_w_c.t - m.c).norm());
    INFO("landmark " << m.id << " " << m.label << " at " << m.c.transpose() << ", " << nearest
                     << " m from the path, " << m.observations << " observations");
    REQUIRE(nearest <= 4.0);
    const double share = static_cast<double>(class_frames[m.label].size()) / static_cast<double>(frames.size());
    REQUIRE((share >= 0.01 || m.observations >= 10));
  }
  std::string classes;
  for (const auto& kv : per_class) classes += kv.first + " " + std::to_string(kv.second) + ", ";
  INFO("landmarks " << res.map.size() << ": " << classes);
  REQUIRE(res.map.size() >= 22);
  REQUIRE(res.map.size() <= 36);

  std::vector<io::TimedPose> gt, est;
  REQUIRE(io::read_tum_trajectory(ds + "/groundtruth.txt", gt, diag));
  REQUIRE(io::read_tum_trajectory(out + "/trajectory.txt", est, diag));
  const io::AteStats ate = io::ate(est, gt);
  INFO("ATE " << ate.rmse << " m over " << ate.pairs << " poses; box correlation " << res.box_correlation);
  REQUIRE(ate.valid);
  REQUIRE(ate.pairs > 2000);
  REQUIRE(ate.rmse <= 0.01);
  if (std::system(("rm -rf '" + dir + "'").c_str()) != 0) WARN("could not remove " << dir);
}
