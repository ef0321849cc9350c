// Occluded box sides (PipelineParams::mask_occluded_sides): a detector boxes
// the visible part of an object, so the side of a box that lies inside the box
// of a nearer object is where that object hides it. The geometry rule, and a
// monocular run in which a refrigerator stands behind a table: its boxes end at
// the table top, and only with the masked side does its height come out right.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "objslam/core/geometry/box.hpp"
#include "objslam/core/pipeline/system.hpp"

using namespace objslam;

TEST_CASE("occluded_sides: a side within a nearer object's box, spanned by it, is masked", "[occlusion]") {
  const Box b(100, 100, 200, 300);
  SECTION("bottom side inside a wide box below (a refrigerator behind a table, seen obliquely)") {
    BoxMask m;
    REQUIRE(occluded_sides(b, Box(50, 250, 400, 450), 4.0, &m) == 1);
    CHECK(m.use[0]);
    CHECK(m.use[1]);
    CHECK(m.use[2]);
    CHECK_FALSE(m.use[3]);
  }
  SECTION("a side on the occluder's edge (a modal box ends there) or within the margin outside it: masked") {
    BoxMask m;
    REQUIRE(occluded_sides(b, Box(50, 300, 400, 450), 4.0, &m) == 1);
    BoxMask m2;
    REQUIRE(occluded_sides(b, Box(50, 303, 400, 450), 4.0, &m2) == 1);
    BoxMask m3;
    REQUIRE(occluded_sides(b, Box(50, 305, 400, 450), 4.0, &m3) == 0);
    CHECK(m3.count() == 4);
  }
  SECTION("the occluder spans less than half of the side: kept") {
    BoxMask m;
    REQUIRE(occluded_sides(b, Box(160, 250, 400, 450), 4.0, &m) == 0);  // x overlap 40 of the width 100
  }
  SECTION("left side inside a box beside it") {
    BoxMask m;
    REQUIRE(occluded_sides(b, Box(20, 80, 130, 320), 4.0, &m) == 1);
    CHECK_FALSE(m.use[0]);
  }
  SECTION("inside a larger box: all four sides; an already masked side is not counted") {
    BoxMask m;
    m.use[0] = false;  // at the image border
    REQUIRE(occluded_sides(b, Box(0, 0, 640, 480), 4.0, &m) == 3);
    CHECK(m.count() == 0);
  }
  SECTION("disjoint boxes: nothing") {
    BoxMask m;
    REQUIRE(occluded_sides(b, Box(300, 300, 400, 400), 4.0, &m) == 0);
  }
}

namespace {

Intrinsics camera() { return Intrinsics{520, 520, 320, 240, 640, 480}; }  // fx fy cx cy, 640x480

Quadric upright(const Vec3& c, const Vec3& s) {
  Quadric q;
  q.R = Mat3::Identity();
  q.t = c;
  q.s = s;
  return q;
}

/// Camera at height 1 m looking along world +y (z up), moving sideways and a
/// little forward; both objects stay inside the image (a box at the border
/// does not initialise a landmark).
Pose camera_pose(int f, int n) {
  const double a = static_cast<double>(f) / (n - 1);
  Pose T;
  T.R.col(0) = Vec3(1, 0, 0);
  T.R.col(1) = Vec3(0, 0, -1);
  T.R.col(2) = Vec3(0, 1, 0);
  T.t = Vec3(-0.4 + 0.8 * a, -1.2 + 0.3 * a, 1.0);
  return T;
}

struct Run {
  Quadric fridge, table;
  bool found = false, found_table = false;
  std::uint64_t sides_occluded = 0;
};

/// Refrigerator (semi-axes 0.35, 0.35, 0.875) behind a table (0.5, 0.4,
/// 0.375): the table hides the lower part, so the refrigerator's box ends at
/// the table's top edge (a modal box, as a detector gives it).
// box_table: the table is a box of its class prior's size (1.6 x 0.9 x
// 0.75 m) and the system models tables as boxes
// (PipelineParams::box_shaped_tables). A table 40 % narrower than its prior
// (the other case's 1.0 x 0.8 m) is placed 0.8 m too far by the box model
// after two monocular keyframes (where the prior's size puts it), reaches
// behind the refrigerator, and that keyframe's refrigerator bottom is not
// masked: measured, the reason the box model is off by default.
Run run(bool mask, bool box_table = false) {
  const Intrinsics K = camera();
  Quadric table = upright(Vec3(0, 2.0, 0.375), box_table ? Vec3(0.8, 0.45, 0.375) : Vec3(0.5, 0.4, 0.375));
  if (box_table) table.shape = QuadricShape::kBox;
  const Quadric fridge = upright(Vec3(0, 3.3, 0.875), Vec3(0.35, 0.35, 0.875));
  SystemConfig cfg;
  cfg.use_depth = false;
  cfg.gravity_given = true;
  cfg.gravity_up_world = Vec3(0, 0, 1);
  cfg.params.pipeline.mask_occluded_sides = mask;
  cfg.params.pipeline.box_shaped_tables = box_table;
  auto sys = std::make_unique<System>();
  REQUIRE(sys->init(cfg, K, nullptr) == Status::kOk);
  const int n = 150;
  for (int f = 0; f < n; ++f) {
    const Pose T = camera_pose(f, n);
    Box bt, bf;
    REQUIRE(predict_box(T, table, K, &bt) == Status::kOk);
    REQUIRE(predict_box(T, fridge, K, &bf) == Status::kOk);
    for (Box* b : {&bt, &bf}) {  // a detector's box lies inside the image
      (*b)(0) = std::fmax((*b)(0), 0.0);
      (*b)(1) = std::fmax((*b)(1), 0.0);
      (*b)(2) = std::fmin((*b)(2), K.width - 1.0);
      (*b)(3) = std::fmin((*b)(3), K.height - 1.0);
    }
    REQUIRE(bt(1) > bf(1));
    REQUIRE(bt(1) < bf(3));
    bf(3) = bt(1);  // hidden below the table top
    std::vector<Detection> dets(2);
    dets[0].box = bt;
    dets[0].label.set("dining table");
    dets[1].box = bf;
    dets[1].label.set("refrigerator");
    for (auto& d : dets) d.score = 0.9;
    SystemInput in;
    in.t_ns = 1'000'000'000LL + static_cast<std::int64_t>(f) * 33'333'333LL;
    in.detections = dets.data();
    in.num_detections = dets.size();
    in.odom_valid = true;
    in.odom_T_w_c = T;
    REQUIRE(sys->track_and_associate(in) == Status::kOk);
    sys->optimize();
  }
  sys->finish();
  Run r;
  r.sides_occluded = sys->counters().sides_occluded;
  LandmarkInfo li;
  for (std::size_t i = 0; i < sys->num_landmarks(); ++i)
    if (sys->landmark(i, &li) && li.confirmed) {
      if (std::string(li.label.c_str()) == "refrigerator") {
        r.fridge = li.q;
        r.found = true;
      } else if (std::string(li.label.c_str()) == "dining table") {
        r.table = li.q;
        r.found_table = true;
      }
    }
  return r;
}

/// Height error of the landmark: its vertical extent (the semi-axis most
/// aligned with z) and the z of its bottom.
double bottom_error(const Quadric& q) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(q.R(2, i)) > std::abs(q.R(2, k))) k = i;
  return std::abs((q.t.z() - q.s(k)) - 0.0);
}

}  // namespace

TEST_CASE("System: a side hidden by a nearer object is not the object's outline (monocular)", "[occlusion][system]") {
  const Run on = run(true), off = run(false);
  REQUIRE(on.found);
  REQUIRE(off.found);
  CHECK(on.sides_occluded > 0);
  CHECK(off.sides_occluded == 0);
  // Without the mask the refrigerator ends where the table hides it (its
  // bottom 0.64 m up, its height shrunk); with it the bottom stays on the
  // floor, where the size prior's height and the visible sides put it.
  const double e_on = bottom_error(on.fridge), e_off = bottom_error(off.fridge);
  INFO("on: t " << on.fridge.t.transpose() << " s " << on.fridge.s.transpose() << "; off: t " << off.fridge.t.transpose() << " s " << off.fridge.s.transpose());
  INFO("bottom error with the mask " << e_on << " m, without " << e_off << " m; centre y " << on.fridge.t.y()
                                      << " / " << off.fridge.t.y());
  CHECK(e_off > 0.4);
  CHECK(e_on < 0.05);
  CHECK(std::abs(on.fridge.t.y() - 3.3) < 0.3);
}

TEST_CASE("System: a box-shaped table modelled as a box comes out where it is, and still masks", "[occlusion][system][boxshape]") {
  const Run box = run(true, true);
  REQUIRE(box.found);
  REQUIRE(box.found_table);
  CHECK(box.sides_occluded > 0);
  CHECK(box.table.is_box());
  INFO("table t " << box.table.t.transpose() << " s " << box.table.s.transpose());
  CHECK((box.table.t - Vec3(0, 2.0, 0.375)).norm() < 0.02);
  CHECK((box.table.s - Vec3(0.8, 0.45, 0.375)).norm() < 0.02);
  CHECK(bottom_error(box.fridge) < 0.05);
}
