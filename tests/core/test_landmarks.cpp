// Landmark life cycle: confirmation, pruning, merging duplicates, counters, capacity.
#include <catch2/catch.hpp>

#include <memory>

#include "objslam/core/frontend/landmarks.hpp"

using namespace objslam;

TEST_CASE("landmarks are confirmed after N observations and pruned when stale") {
  auto t = std::make_unique<LandmarkTable>();
  FrontendParams p;
  p.confirm_min_obs_depth = 3;
  p.prune_unconfirmed_after_frames = 10;
  std::int32_t a = -1, b = -1;
  REQUIRE(t->create(Label("chair"), 1, 100, &a) == Status::kOk);
  REQUIRE(t->create(Label("cup"), 1, 100, &b) == Status::kOk);
  REQUIRE(a != b);
  MapLandmark m[2];
  m[0].id = a;
  m[0].q.t = Vec3(0, 0, 2);
  m[0].q.s = Vec3(0.3, 0.3, 0.3);
  m[1] = m[0];
  m[1].id = b;
  StaticVector<std::int32_t, cap::kMaxLandmarks> confirmed, pruned;
  for (std::uint32_t f = 1; f <= 3; ++f) {
    REQUIRE(t->observe(a, f, 100 * f) == Status::kOk);
    // Depth-supported views from the origin along +z: the rule of confirm_min_obs_depth.
    REQUIRE(t->add_view(a, Vec3(0.05 * f, 0, 0), Vec3(0, 0, 1), 0.1, true, false, f, p) == Status::kOk);
    confirmed.clear();
    t->confirm(MapView{m, 1}, p, &confirmed, &pruned);
    REQUIRE(confirmed.size() == (f == 3 ? 1u : 0u));
  }
  REQUIRE(t->find(a)->confirmed);
  REQUIRE(t->observe(b, 1, 100) == Status::kOk);
  REQUIRE_FALSE(t->find(b)->confirmed);
  REQUIRE(t->observe(99, 1, 0) == Status::kNotFound);
  REQUIRE(pruned.empty());
  t->prune(11, p, &pruned);
  REQUIRE(pruned.empty());
  t->prune(12, p, &pruned);
  REQUIRE(pruned.size() == 1);
  REQUIRE(pruned[0] == b);
  REQUIRE(t->find(b) == nullptr);
  t->prune(500, p, &pruned);  // confirmed ones stay
  REQUIRE(t->find(a) != nullptr);
  REQUIRE(t->events().created == 2);
  REQUIRE(t->events().confirmed == 1);
  REQUIRE(t->events().pruned == 1);
}

TEST_CASE("duplicate landmarks are merged after converging together") {
  auto t = std::make_unique<LandmarkTable>();
  FrontendParams p;
  p.merge_consistent_frames = 3;
  std::int32_t id[4];
  const char* labels[4] = {"chair", "chair", "cup", "truck"};
  for (int k = 0; k < 4; ++k) REQUIRE(t->create(Label(labels[k]), 0, 0, &id[k]) == Status::kOk);
  for (int k = 0; k < 5; ++k) REQUIRE(t->observe(id[1], static_cast<std::uint32_t>(k), 0) == Status::kOk);
  REQUIRE(t->observe(id[0], 0, 0) == Status::kOk);
  t->link_track(id[0], 7);
  MapLandmark m[4];
  for (int k = 0; k < 4; ++k) {
    m[k].id = id[k];
    m[k].label.set(labels[k]);
    m[k].q.s = Vec3(0.3, 0.3, 0.3);
  }
  m[0].q.t = Vec3(1, 1, 0);
  m[1].q.t = Vec3(1.1, 1, 0);  // 0.1 m from 0, same class: duplicate
  m[2].q.t = Vec3(1.0, 1.05, 0);  // a cup at the same place: not a duplicate (class)
  m[2].q.s = Vec3(0.05, 0.05, 0.05);
  m[3].q.t = Vec3(5, 5, 0);
  const MapView mv{m, 4};
  StaticVector<LandmarkMerge, cap::kMaxLandmarks> merges;
  t->merge(mv, p, &merges);
  t->merge(mv, p, &merges);
  REQUIRE(merges.empty());
  t->merge(mv, p, &merges);
  REQUIRE(merges.size() == 1);
  REQUIRE(merges[0].kept == id[1]);  // more observations
  REQUIRE(merges[0].removed == id[0]);
  REQUIRE(t->find(id[0]) == nullptr);
  const LandmarkMeta* k = t->find(id[1]);
  REQUIRE(k->observations == 6);
  REQUIRE(k->tracks.size() == 1);
  REQUIRE(k->tracks[0] == 7);
  REQUIRE(t->find(id[2]) != nullptr);
  REQUIRE(t->events().merged == 1);
  // A pair that separates again restarts its streak.
  merges.clear();
  MapLandmark m2[2] = {m[1], m[3]};
  m2[1].label.set("chair");
  m2[1].q.t = Vec3(1.05, 1, 0);
  REQUIRE(t->find(id[3]) != nullptr);
  t->merge(MapView{m2, 2}, p, &merges);
  m2[1].q.t = Vec3(3, 1, 0);
  t->merge(MapView{m2, 2}, p, &merges);
  m2[1].q.t = Vec3(1.05, 1, 0);
  t->merge(MapView{m2, 2}, p, &merges);
  t->merge(MapView{m2, 2}, p, &merges);
  REQUIRE(merges.empty());  // labels chair vs truck in the table: not similar
}

TEST_CASE("landmark table capacity is a counted refusal") {
  auto t = std::make_unique<LandmarkTable>();
  std::int32_t id = -1;
  for (std::size_t k = 0; k < cap::kMaxLandmarks; ++k) REQUIRE(t->create(Label("x"), 0, 0, &id) == Status::kOk);
  REQUIRE(t->create(Label("x"), 0, 0, &id) == Status::kCapacityExceeded);
  REQUIRE(t->events().refused == 1);
  REQUIRE(t->size() == cap::kMaxLandmarks);
}

TEST_CASE("a landmark's label is the majority of its observations' labels") {
  FrontendParams p;
  LandmarkTable t;
  t.clear();
  std::int32_t id = -1;
  REQUIRE(t.create(Label("cup"), 0, 0, &id) == Status::kOk);
  const Label cup("cup"), bottle("bottle"), vase("vase");
  REQUIRE(t.observe(id, 0, 0, &cup) == Status::kOk);
  REQUIRE(t.observe(id, 1, 1, &bottle) == Status::kOk);
  REQUIRE(t.find(id)->label == cup);  // tie: the current label stays
  REQUIRE(t.observe(id, 2, 2, &bottle) == Status::kOk);
  REQUIRE(t.find(id)->label == bottle);  // 2 bottle vs 1 cup
  REQUIRE(t.observe(id, 3, 3, &vase) == Status::kOk);
  REQUIRE(t.find(id)->label == bottle);
  REQUIRE(t.find(id)->observations == 4);
  // No label: counted as an observation, no vote.
  REQUIRE(t.observe(id, 4, 4) == Status::kOk);
  REQUIRE(t.find(id)->observations == 5);
  REQUIRE(t.find(id)->label == bottle);
}

TEST_CASE("a landmark its views do not determine merges along its rays with a determined one") {
  // FrontendParams::merge_along_rays. Landmark a (a monocular guess, 1 m too
  // far along its rays) and landmark b (determined) are both cups, never seen
  // together; b's centroid lies in every box a was seen in. Far apart, so no
  // other overlap test holds; along the rays they are one cup, and b's place
  // is kept although a has more observations.
  for (bool on : {false, true}) {
    auto t = std::make_unique<LandmarkTable>();
    FrontendParams p;
    p.confirm_min_obs_depth = 3;
    p.merge_consistent_frames = 3;
    p.merge_along_rays = on;
    std::int32_t a = -1, b = -1;
    REQUIRE(t->create(Label("cup"), 1, 100, &a) == Status::kOk);
    REQUIRE(t->create(Label("cup"), 1, 100, &b) == Status::kOk);
    MapLandmark m[2];
    m[0].id = a;
    m[0].label.set("cup");
    m[0].q.t = Vec3(0, 0, 3);
    m[0].q.s = Vec3(0.05, 0.05, 0.06);
    m[0].constrained = false;
    m[1] = m[0];
    m[1].id = b;
    m[1].q.t = Vec3(0, 0, 2);
    m[1].constrained = true;
    StaticVector<std::int32_t, cap::kMaxLandmarks> confirmed, pruned;
    for (std::uint32_t f = 1; f <= 4; ++f) {
      // a: four views from near the origin, looking along +z (2 degrees across).
      REQUIRE(t->observe(a, f, 100 * f) == Status::kOk);
      REQUIRE(t->add_view(a, Vec3(0.01 * f, 0, 0), Vec3(0, 0, 1), 0.03, true, false, f, p) == Status::kOk);
    }
    for (std::uint32_t f = 5; f <= 7; ++f) {
      // b: three later views from the side.
      REQUIRE(t->observe(b, f, 100 * f) == Status::kOk);
      const Vec3 o(1.5, 0, 2), d = (m[1].q.t - o).normalized();
      REQUIRE(t->add_view(b, o + Vec3(0, 0.01 * f, 0), d, 0.03, true, false, f, p) == Status::kOk);
    }
    t->confirm(MapView{m, 2}, p, &confirmed, &pruned);
    REQUIRE(t->find(a)->confirmed);
    REQUIRE(t->find(b)->confirmed);
    StaticVector<LandmarkMerge, cap::kMaxLandmarks> merges;
    for (int k = 0; k < 3; ++k) t->merge(MapView{m, 2}, p, &merges);
    INFO("merge_along_rays " << on);
    if (!on) {
      REQUIRE(merges.empty());
      continue;
    }
    REQUIRE(merges.size() == 1);
    REQUIRE(merges[0].kept == b);  // determined, although a has more observations
    REQUIRE(merges[0].removed == a);
    // Both undetermined: no merge along rays (neither place is known).
    auto t2 = std::make_unique<LandmarkTable>();
    REQUIRE(t2->create(Label("cup"), 1, 100, &a) == Status::kOk);
    REQUIRE(t2->create(Label("cup"), 1, 100, &b) == Status::kOk);
    for (std::uint32_t f = 1; f <= 4; ++f) {
      REQUIRE(t2->observe(a, f, 100 * f) == Status::kOk);
      REQUIRE(t2->add_view(a, Vec3(0.01 * f, 0, 0), Vec3(0, 0, 1), 0.03, true, false, f, p) == Status::kOk);
      REQUIRE(t2->observe(b, f + 4, 100 * f + 400) == Status::kOk);
      REQUIRE(t2->add_view(b, Vec3(1.5, 0.01 * f, 2), (m[1].q.t - Vec3(1.5, 0, 2)).normalized(), 0.03, true, false, f + 4, p) ==
              Status::kOk);
    }
    m[0].id = a;
    m[1].id = b;
    m[1].constrained = false;
    t2->confirm(MapView{m, 2}, p, &confirmed, &pruned);
    merges.clear();
    for (int k = 0; k < 3; ++k) t2->merge(MapView{m, 2}, p, &merges);
    REQUIRE(merges.empty());
  }
}
