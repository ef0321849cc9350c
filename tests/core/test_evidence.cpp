// Evidence before confirmation and duplicate merging (docs/FRONTEND.md,
// "Evidence before confirmation", "Duplicates"): rare classes never confirm,
// monocular landmarks need parallax and must be in front of every camera that
// saw them, depth-supported landmarks confirm from two views, confusable
// duplicates merge unless they were seen in the same frame.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "objslam/core/frontend/frontend.hpp"
#include "objslam/core/frontend/landmarks.hpp"
#include "objslam/core/geometry/box.hpp"
#include "core_test_util.hpp"

using namespace objslam;

namespace {

Quadric sphere(const Vec3& t, double r) {
  Quadric q;
  q.t = t;
  q.s = Vec3(r, r, r);
  return q;
}

/// A view from camera centre o towards x (box-centre ray through x), box radius 3 degrees.
void view_of(LandmarkTable* t, std::int32_t id, const Vec3& o, const Vec3& x, bool depth, std::uint32_t frame,
             const FrontendParams& p) {
  REQUIRE(t->add_view(id, o, x - o, 3.0 * M_PI / 180.0, depth, false, frame, p) == Status::kOk);
}

/// n observations of landmark id at x from cameras on a line from a to b.
void observe_line(LandmarkTable* t, std::int32_t id, const Vec3& x, const Vec3& a, const Vec3& b, int n, bool depth,
                  std::uint32_t first_frame, const FrontendParams& p) {
  for (int k = 0; k < n; ++k) {
    const double s = n > 1 ? static_cast<double>(k) / (n - 1) : 0.0;
    const std::uint32_t f = first_frame + static_cast<std::uint32_t>(k);
    REQUIRE(t->observe(id, f, f) == Status::kOk);
    view_of(t, id, a + s * (b - a), x, depth, f, p);
  }
}

}  // namespace

TEST_CASE("monocular landmarks confirm only with enough views and parallax, in front of every camera") {
  auto t = std::make_unique<LandmarkTable>();
  const FrontendParams p;
  const Vec3 x(0, 3, 0.5);
  std::int32_t good = -1, rare = -1, flat = -1, behind = -1;
  REQUIRE(t->create(Label("chair"), 0, 0, &good) == Status::kOk);
  REQUIRE(t->create(Label("giraffe"), 0, 0, &rare) == Status::kOk);
  REQUIRE(t->create(Label("chair"), 0, 0, &flat) == Status::kOk);
  REQUIRE(t->create(Label("chair"), 0, 0, &behind) == Status::kOk);
  // good: 12 views along a 1 m baseline at 3 m (~19 degrees of parallax).
  observe_line(t.get(), good, x, Vec3(-0.5, 0, 0.5), Vec3(0.5, 0, 0.5), 12, false, 1, p);
  // rare: the same geometry, but seen in 3 frames only (a class the detector rarely reports).
  observe_line(t.get(), rare, x, Vec3(-0.5, 0, 0.5), Vec3(0.5, 0, 0.5), 3, false, 1, p);
  // flat: 40 views, camera turning on the spot (no baseline, so no parallax: placed by the size prior only).
  observe_line(t.get(), flat, x, Vec3(0, 0, 0.5), Vec3(0, 0, 0.5), 40, false, 1, p);
  // behind: good views, but the map put the centroid behind the cameras.
  observe_line(t.get(), behind, x, Vec3(-0.5, 0, 0.5), Vec3(0.5, 0, 0.5), 12, false, 1, p);
  REQUIRE(t->find(good)->parallax_deg > p.confirm_min_parallax_deg);
  REQUIRE(t->find(flat)->parallax_deg == 0.0);

  MapLandmark m[4];
  const std::int32_t ids[4] = {good, rare, flat, behind};
  for (int k = 0; k < 4; ++k) {
    m[k].id = ids[k];
    m[k].q = sphere(x, 0.3);
  }
  m[3].q.t = Vec3(0, -2, 0.5);
  StaticVector<std::int32_t, cap::kMaxLandmarks> confirmed, pruned;
  t->confirm(MapView{m, 4}, p, &confirmed, &pruned);
  REQUIRE(confirmed.size() == 1);
  REQUIRE(confirmed[0] == good);
  REQUIRE(t->find(good)->confirmed);
  REQUIRE_FALSE(t->find(rare)->confirmed);
  REQUIRE_FALSE(t->find(flat)->confirmed);
  // Behind a camera that saw it: pruned at once, counted as a geometry prune.
  REQUIRE(pruned.size() == 1);
  REQUIRE(pruned[0] == behind);
  REQUIRE(t->find(behind) == nullptr);
  REQUIRE(t->events().pruned_geometry == 1);

  // The good landmark's geometry rule can fail: a centroid outside the boxes (here 1 m aside) waits.
  auto t2 = std::make_unique<LandmarkTable>();
  std::int32_t off = -1;
  REQUIRE(t2->create(Label("chair"), 0, 0, &off) == Status::kOk);
  observe_line(t2.get(), off, x, Vec3(-0.5, 0, 0.5), Vec3(0.5, 0, 0.5), 12, false, 1, p);
  MapLandmark mo{off, sphere(x + Vec3(1.0, 0, 0), 0.3), Label("chair")};
  confirmed.clear();
  t2->confirm(MapView{&mo, 1}, p, &confirmed, &pruned);
  REQUIRE(confirmed.empty());
  // ... and one farther than confirm_max_range_m from every camera (the 12 m "giraffe") waits too.
  auto t3 = std::make_unique<LandmarkTable>();
  std::int32_t far = -1;
  const Vec3 xf(0, 12, 0.5);
  REQUIRE(t3->create(Label("chair"), 0, 0, &far) == Status::kOk);
  observe_line(t3.get(), far, xf, Vec3(-2, 0, 0.5), Vec3(2, 0, 0.5), 12, false, 1, p);
  REQUIRE(t3->find(far)->parallax_deg > p.confirm_min_parallax_deg);
  MapLandmark mf{far, sphere(xf, 0.3), Label("chair")};
  t3->confirm(MapView{&mf, 1}, p, &confirmed, &pruned);
  REQUIRE(confirmed.empty());
}

TEST_CASE("a depth-supported landmark seen in two frames is confirmed") {
  auto t = std::make_unique<LandmarkTable>();
  const FrontendParams p;
  const Vec3 x(0, 2, 0.5);
  std::int32_t a = -1, b = -1;
  REQUIRE(t->create(Label("sofa"), 0, 0, &a) == Status::kOk);
  REQUIRE(t->create(Label("sofa"), 0, 0, &b) == Status::kOk);
  // Two sparse views 0.5 m apart with depth.
  observe_line(t.get(), a, x, Vec3(0, 0, 0.5), Vec3(0.5, 0, 0.5), 2, true, 1, p);
  // The same two views without depth: not enough for a monocular landmark.
  observe_line(t.get(), b, x, Vec3(0, 0, 0.5), Vec3(0.5, 0, 0.5), 2, false, 1, p);
  MapLandmark m[2] = {{a, sphere(x, 0.4), Label("sofa")}, {b, sphere(x, 0.4), Label("sofa")}};
  StaticVector<std::int32_t, cap::kMaxLandmarks> confirmed, pruned;
  t->confirm(MapView{m, 2}, p, &confirmed, &pruned);
  REQUIRE(confirmed.size() == 1);
  REQUIRE(confirmed[0] == a);
  REQUIRE(pruned.empty());
}

TEST_CASE("a view whose box is cut by the image border does not bound the landmark's centre") {
  // An object at the image edge: its boxes hold only the visible part, so the centre lies outside
  // them (here 0.6 m aside at 2 m, ~17 degrees off the box's ray, its radius 3 degrees).
  const FrontendParams p;
  const Vec3 visible(-0.6, 2, 0.5);
  // Three depth views of the visible part, cut or whole; the map's centre at x. Returns the
  // number confirmed, and the number pruned in *pruned_n.
  const auto confirm_at = [&](bool cut, const Vec3& x, std::size_t* pruned_n) {
    auto t = std::make_unique<LandmarkTable>();
    std::int32_t a = -1;
    REQUIRE(t->create(Label("bed"), 0, 0, &a) == Status::kOk);
    for (std::uint32_t f = 1; f <= 3; ++f) {
      const Vec3 o(0.1 * f, 0, 0.5);
      REQUIRE(t->observe(a, f, f) == Status::kOk);
      REQUIRE(t->add_view(a, o, visible - o, 3.0 * M_PI / 180.0, true, cut, f, p) == Status::kOk);
    }
    MapLandmark m{a, sphere(x, 0.5), Label("bed")};
    StaticVector<std::int32_t, cap::kMaxLandmarks> confirmed, pruned;
    t->confirm(MapView{&m, 1}, p, &confirmed, &pruned);
    *pruned_n = pruned.size();
    return confirmed.size();
  };
  std::size_t pruned = 0;
  // Whole boxes: the centre outside them waits; cut boxes: they say nothing about it.
  CHECK(confirm_at(false, Vec3(0, 2, 0.5), &pruned) == 0);
  CHECK(pruned == 0);
  CHECK(confirm_at(true, Vec3(0, 2, 0.5), &pruned) == 1);
  CHECK(pruned == 0);
  // In front of every camera is still asked of cut views: a centre behind them is pruned.
  CHECK(confirm_at(true, Vec3(0, -2, 0.5), &pruned) == 0);
  CHECK(pruned == 1);
}

TEST_CASE("confusable duplicates merge; co-visible neighbours do not") {
  FrontendParams p;
  p.merge_consistent_frames = 2;
  // cup and bowl at the same place (GloVe: 8.9 apart, so only the confusion list relates them).
  auto run_pair = [&](const char* la, const char* lb, const Vec3& tb, bool seen_together, const FrontendParams& pp) {
    auto t = std::make_unique<LandmarkTable>();
    std::int32_t a = -1, b = -1;
    REQUIRE(t->create(Label(la), 0, 0, &a) == Status::kOk);
    REQUIRE(t->create(Label(lb), 0, 0, &b) == Status::kOk);
    REQUIRE(t->observe(a, 1, 1) == Status::kOk);
    REQUIRE(t->observe(a, 2, 2) == Status::kOk);
    REQUIRE(t->observe(b, 5, 5) == Status::kOk);
    if (seen_together) t->co_observed(a, b);
    REQUIRE(t->covisible(a, b) == seen_together);
    MapLandmark m[2] = {{a, sphere(Vec3(1, 1, 0.8), 0.05), Label(la)}, {b, sphere(tb, 0.05), Label(lb)}};
    StaticVector<LandmarkMerge, cap::kMaxLandmarks> merges;
    for (int k = 0; k < 3; ++k) t->merge(MapView{m, 2}, pp, &merges);
    return merges.size();
  };
  const Vec3 same(1.03, 1, 0.8), beside(1.12, 1, 0.8);
  REQUIRE(run_pair("cup", "bowl", same, false, p) == 1);
  FrontendParams no_list = p;
  no_list.merge_confusable_labels = "";
  REQUIRE(run_pair("cup", "bowl", same, false, no_list) == 0);
  // Two cups side by side (2.4 radii apart: outside each other) that were seen together: two objects.
  REQUIRE(run_pair("cup", "cup", beside, true, p) == 0);
  // Even overlapping, two cups matched in one frame are never merged ...
  REQUIRE(run_pair("cup", "cup", same, true, p) == 0);
  // ... while the same pair never seen together is.
  REQUIRE(run_pair("cup", "cup", same, false, p) == 1);
  // Unrelated classes at the same place stay apart.
  REQUIRE(run_pair("cup", "keyboard", same, false, p) == 0);
}

TEST_CASE("a merge keeps views, co-visibility and the observation count") {
  FrontendParams p;
  p.merge_consistent_frames = 1;
  auto t = std::make_unique<LandmarkTable>();
  std::int32_t a = -1, b = -1, c = -1;
  REQUIRE(t->create(Label("cup"), 0, 0, &a) == Status::kOk);
  REQUIRE(t->create(Label("wine glass"), 0, 0, &b) == Status::kOk);
  REQUIRE(t->create(Label("cup"), 0, 0, &c) == Status::kOk);
  const Vec3 x(0, 2, 0.8);
  observe_line(t.get(), a, x, Vec3(-0.5, 0, 0.8), Vec3(0, 0, 0.8), 6, false, 1, p);
  observe_line(t.get(), b, x, Vec3(0.1, 0, 0.8), Vec3(0.5, 0, 0.8), 5, false, 20, p);
  t->co_observed(b, c);  // c was seen with b, so after the merge with a, also with a
  MapLandmark m[3] = {{a, sphere(x, 0.05), Label("cup")},
                      {b, sphere(x + Vec3(0.01, 0, 0), 0.05), Label("wine glass")},
                      {c, sphere(Vec3(3, 3, 0), 0.05), Label("cup")}};
  StaticVector<LandmarkMerge, cap::kMaxLandmarks> merges;
  t->merge(MapView{m, 3}, p, &merges);
  REQUIRE(merges.size() == 1);
  REQUIRE(merges[0].kept == a);
  const LandmarkMeta* k = t->find(a);
  REQUIRE(k->observations == 11);
  REQUIRE(t->covisible(a, c));
  REQUIRE(k->parallax_deg > 10.0);  // the two halves of the baseline together
}

TEST_CASE("labels_confusable and class_min_score parse their documented strings") {
  REQUIRE(labels_confusable("cup", "bowl", "cup,bowl,wine glass;tv,laptop"));
  REQUIRE(labels_confusable("wine glass", "cup", "cup,bowl,wine glass;tv,laptop"));
  REQUIRE(labels_confusable("TV", "laptop", "cup,bowl,wine glass;tv,laptop"));
  REQUIRE_FALSE(labels_confusable("cup", "laptop", "cup,bowl,wine glass;tv,laptop"));
  REQUIRE_FALSE(labels_confusable("cu", "bowl", "cup,bowl"));
  REQUIRE_FALSE(labels_confusable("cup", "bowl", ""));
  REQUIRE_FALSE(labels_confusable("cup", "bowl", nullptr));
  FrontendParams p;
  p.min_score = 0.3;
  REQUIRE(class_min_score("person", p) == 0.3);
  p.class_min_score = "person:0.65;dining table:0.5;bad;tv:";
  REQUIRE(class_min_score("person", p) == Approx(0.65));
  REQUIRE(class_min_score("dining table", p) == Approx(0.5));
  REQUIRE(class_min_score("dining", p) == 0.3);
  REQUIRE(class_min_score("tv", p) == 0.3);  // malformed entry: the default
  REQUIRE(class_min_score("cup", p) == 0.3);
}

TEST_CASE("Frontend: per-class score threshold and a rare class never becomes a landmark") {
  Intrinsics K = objslam::test::small_K(280);
  FrontendParams p;
  p.class_min_score = "person:0.8";
  auto fe = std::make_unique<Frontend>();
  auto in = std::make_unique<FrameInput>();
  auto out = std::make_unique<FrontendOutput>();
  REQUIRE(fe->init(p, nullptr, K) == Status::kOk);
  // A chair 3 m ahead seen from a camera sliding 2 cm per frame (60 frames: 1.2 m, 22 degrees);
  // a "giraffe" box beside it in frames 10-14 only (4 observations: the old 3-observation rule confirmed it); a person at score 0.7 throughout.
  Quadric chair = sphere(Vec3(0, 3, 0.5), 0.3);
  Quadric giraffe = sphere(Vec3(0.9, 3, 0.5), 0.3);
  Quadric person = sphere(Vec3(-0.9, 3, 0.5), 0.3);
  std::array<MapLandmark, cap::kMaxLandmarks> map{};
  std::size_t nmap = 0;
  bool chair_confirmed = false;
  for (int f = 0; f < 60; ++f) {
    Pose T;
    T.R.col(0) = Vec3(1, 0, 0);
    T.R.col(1) = Vec3(0, 0, -1);
    T.R.col(2) = Vec3(0, 1, 0);
    T.t = Vec3(-0.6 + 0.02 * f, 0, 0.5);
    in->T_w_c = T;
    in->t_ns = f * 33333333LL;
    in->detections.clear();
    auto add = [&](const Quadric& q, const char* label, double score) {
      Box b;
      REQUIRE(predict_box(T, q, K, &b) == Status::kOk);
      Detection* d = in->detections.emplace_back();
      d->box = b;
      d->label.set(label);
      d->score = score;
    };
    add(chair, "chair", 0.9);
    if (f >= 10 && f <= 14) add(giraffe, "giraffe", 0.9);
    add(person, "person", 0.7);
    REQUIRE(fe->process(*in, MapView{map.data(), nmap}, out.get()) == Status::kOk);
    REQUIRE(out->detections.back().reason == IgnoreReason::kLowScore);  // person below its class threshold
    // Stand-in for the solver: new landmarks enter at the true position of their object.
    for (std::size_t i = 0; i < out->detections.size(); ++i) {
      const DetectionOutcome& o = out->detections[i];
      if (o.action != DetectionAction::kNewLandmark) continue;
      map[nmap].id = o.landmark_id;
      map[nmap].label = in->detections[i].label;
      map[nmap].q = std::string(in->detections[i].label.c_str()) == "chair" ? chair : giraffe;
      ++nmap;
    }
    for (std::int32_t id : out->confirmed)
      for (std::size_t k = 0; k < nmap; ++k)
        if (map[k].id == id) {
          REQUIRE(std::string(map[k].label.c_str()) == "chair");
          chair_confirmed = true;
        }
  }
  REQUIRE(chair_confirmed);
  for (std::size_t k = 0; k < fe->landmarks().size(); ++k)
    if (fe->landmarks()[k].label == Label("giraffe")) REQUIRE_FALSE(fe->landmarks()[k].confirmed);
}
