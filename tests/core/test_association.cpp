// Long-term association (Eq. (4)-(5)): weights, gates, semantic term, track bonus.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <memory>

#include "objslam/core/frontend/association.hpp"
#include "objslam/core/geometry/box.hpp"
#include "core_test_util.hpp"

using namespace objslam;

namespace {

Intrinsics intr() { return objslam::test::small_K(300); }

MapLandmark lm(std::int32_t id, const Vec3& t, double s, const char* label) {
  MapLandmark m;
  m.id = id;
  m.q.t = t;
  m.q.s = Vec3(s, s, s);
  m.label.set(label);
  return m;
}

AssocDetection det_of(const MapLandmark& m, const Pose& T, const Intrinsics& K, const char* label, double shift) {
  AssocDetection d;
  REQUIRE(predict_box(T, m.q, K, &d.box) == Status::kOk);
  d.box += Box(shift, 0, shift, 0);
  d.label.set(label);
  d.valid = true;
  return d;
}

}  // namespace

TEST_CASE("association weight is Eq. (4)") {
  FrontendParams p;
  p.assoc_w_semantic = 0.7;
  p.assoc_w_distance = 0.2;
  p.assoc_dist_floor_m = 0.1;
  REQUIRE(association_weight(0.5, true, false, 0.0, p) == Approx(1.2));
  REQUIRE(association_weight(0.5, false, false, 0.0, p) == Approx(0.5));
  REQUIRE(association_weight(0.5, true, true, 0.4, p) == Approx(0.5 + 0.7 + 0.2 / 0.4));
  // Below the floor the distance term saturates at w_d / floor.
  REQUIRE(association_weight(0.0, false, true, 0.0, p) == Approx(2.0));
  REQUIRE(association_weight(0.0, false, true, 0.05, p) == Approx(2.0));
}

TEST_CASE("associator matches by IoU, label similarity and depth centroid") {
  const Intrinsics K = intr();
  const Pose T;  // identity: camera at origin looking along +z
  FrontendParams p;
  auto as = std::make_unique<Associator>();
  MapLandmark map[3] = {lm(10, Vec3(-0.6, 0, 3), 0.25, "chair"), lm(11, Vec3(0.6, 0, 3), 0.25, "chair"),
                        lm(12, Vec3(0, 0.5, 4), 0.2, "cup")};
  const MapView mv{map, 3};
  AssocDetection d[4] = {det_of(map[1], T, K, "chair", 2.0), det_of(map[0], T, K, "chair", -3.0),
                         det_of(map[2], T, K, "cup", 0.0), det_of(map[2], T, K, "car", 0.0)};
  d[3].box += Box(60, 0, 60, 0);  // a car far from everything
  AssocResult r[4];
  REQUIRE(as->associate(d, 4, mv, T, K, p, r) == Status::kOk);
  REQUIRE(r[0].map_index == 1);
  REQUIRE(r[1].map_index == 0);
  REQUIRE(r[2].map_index == 2);
  REQUIRE(r[3].map_index == -1);
  REQUIRE(r[0].iou > 0.8);
  REQUIRE(r[0].weight == Approx(r[0].iou + p.assoc_w_semantic));

  // A dissimilar label over the cup: gated out when labels must be similar, matched when not.
  d[2].label.set("car");
  p.assoc_require_similar_label = true;  // the default is false (label votes handle confusion)
  REQUIRE(as->associate(d, 3, mv, T, K, p, r) == Status::kOk);
  REQUIRE(r[2].map_index == -1);
  p.assoc_require_similar_label = false;
  p.assoc_min_weight = 0.5;
  REQUIRE(as->associate(d, 3, mv, T, K, p, r) == Status::kOk);
  REQUIRE(r[2].map_index == 2);
  p = FrontendParams{};
  d[2].label.set("cup");

  // Depth centroid: a box with no overlap still matches when t_hat is next to the landmark.
  AssocDetection far = det_of(map[2], T, K, "cup", 40.0);
  REQUIRE(box_iou(far.box, d[2].box) == 0.0);
  AssocResult r1;
  REQUIRE(as->associate(&far, 1, mv, T, K, p, &r1) == Status::kOk);
  REQUIRE(r1.map_index == -1);
  far.has_centroid = true;
  far.centroid_w = map[2].q.t + Vec3(0.05, 0, 0);
  REQUIRE(as->associate(&far, 1, mv, T, K, p, &r1) == Status::kOk);
  REQUIRE(r1.map_index == 2);
  REQUIRE(r1.weight == Approx(p.assoc_w_semantic + p.assoc_w_distance / 0.1));
}

TEST_CASE("a track keeps its landmark unless the LSAP strongly disagrees") {
  const Intrinsics K = intr();
  const Pose T;
  FrontendParams p;
  auto as = std::make_unique<Associator>();
  MapLandmark map[2] = {lm(1, Vec3(-0.15, 0, 3), 0.25, "chair"), lm(2, Vec3(0.15, 0, 3), 0.25, "chair")};
  const MapView mv{map, 2};
  // The detection overlaps landmark 2 better, but its track is linked to landmark 1.
  AssocDetection d = det_of(map[1], T, K, "chair", -5.0);
  AssocResult r;
  REQUIRE(as->associate(&d, 1, mv, T, K, p, &r) == Status::kOk);
  REQUIRE(r.map_index == 1);
  REQUIRE_FALSE(r.via_track);
  d.track_landmark = 1;
  REQUIRE(as->associate(&d, 1, mv, T, K, p, &r) == Status::kOk);
  REQUIRE(r.map_index == 0);
  REQUIRE(r.via_track);
  // Strong disagreement: the track's landmark is far away and the bonus is small.
  map[0].q.t = Vec3(-1.2, 0, 3);
  p.assoc_track_bonus = 0.2;
  REQUIRE(as->associate(&d, 1, mv, T, K, p, &r) == Status::kOk);
  REQUIRE(r.map_index == 1);
}
