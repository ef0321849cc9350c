// Evaluation metrics: ATE (association + Horn alignment), object matching
// (TP/FP/FN, gate, labels), per-object errors, readers' file:line errors,
// the IoU-over-time curves.
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "objslam/core/geometry/so3.hpp"
#include "objslam/eval/eval.hpp"
#include "test_support.hpp"

using namespace objslam;
using namespace objslam::sim;
using namespace objslam::eval;

using objslam::test::make_temp_dir;
using objslam::test::write_file;

namespace {


std::string diag_text(const Diagnostics& d) {
  std::string s;
  for (const auto& it : d.items()) s += it.str() + "\n";
  return s;
}

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

std::string quat_wxyz(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  return fmt(q.w()) + "," + fmt(q.x()) + "," + fmt(q.y()) + "," + fmt(q.z());
}

std::string tum_line(const TimedPose& p) {
  const Eigen::Quaterniond q(p.pose.R);
  char b[256];
  std::snprintf(b, sizeof b, "%lld.%09lld %.12g %.12g %.12g %.12g %.12g %.12g %.12g\n",
                static_cast<long long>(p.t_ns / 1000000000), static_cast<long long>(p.t_ns % 1000000000),
                p.pose.t.x(), p.pose.t.y(), p.pose.t.z(), q.x(), q.y(), q.z(), q.w());
  return b;
}

// A non-planar camera path (a rising ellipse with some wobble).
std::vector<TimedPose> make_path(std::size_t n, std::int64_t t0_ns = 100'000'000'000, std::int64_t dt_ns = 100'000'000) {
  std::vector<TimedPose> v;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) * 0.13;
    TimedPose p;
    p.t_ns = t0_ns + dt_ns * static_cast<std::int64_t>(i);
    p.pose.t = Vec3(2.0 * std::cos(s), 1.2 * std::sin(s), 0.3 * s + 0.2 * std::sin(3.0 * s));
    p.pose.R = so3::Exp(Vec3(0.1 * s, -0.05 * s, 0.4 * s));
    v.push_back(p);
  }
  return v;
}

Pose some_transform() {
  Pose T;
  T.R = so3::Exp(Vec3(0.3, -0.7, 1.9));
  T.t = Vec3(4.0, -2.5, 0.75);
  return T;
}

GtObject gt_obj(long inst, const char* label, const Vec3& c, const Vec3& d, const Mat3& R = Mat3::Identity()) {
  GtObject g;
  g.instance = inst;
  g.label = label;
  g.c = c;
  g.d = d;
  g.R = R;
  return g;
}

EstObject est_obj(long id, const char* label, const Vec3& c, const Vec3& a, long obs = 10,
                  const Mat3& R = Mat3::Identity()) {
  EstObject e;
  e.id = id;
  e.label = label;
  e.c = c;
  e.a = a;
  e.R = R;
  e.observations = obs;
  return e;
}

std::string map_csv(const std::vector<EstObject>& est) {
  std::string s = "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations\n";
  for (const auto& e : est)
    s += std::to_string(e.id) + "," + e.label + "," + fmt(e.c.x()) + "," + fmt(e.c.y()) + "," + fmt(e.c.z()) + "," +
         fmt(e.a.x()) + "," + fmt(e.a.y()) + "," + fmt(e.a.z()) + "," + quat_wxyz(e.R) + "," +
         std::to_string(e.observations) + "\n";
  return s;
}

std::string objects_csv(const std::vector<GtObject>& gt) {
  std::string s = "instance,label,cx,cy,cz,dx,dy,dz,qw,qx,qy,qz\n";
  for (const auto& g : gt)
    s += std::to_string(g.instance) + "," + g.label + "," + fmt(g.c.x()) + "," + fmt(g.c.y()) + "," + fmt(g.c.z()) +
         "," + fmt(g.d.x()) + "," + fmt(g.d.y()) + "," + fmt(g.d.z()) + "," + quat_wxyz(g.R) + "\n";
  return s;
}

std::vector<GtObject> scene() {
  return {gt_obj(1, "chair", Vec3(1.0, 0.5, 0.45), Vec3(0.5, 0.55, 0.9)),
          gt_obj(2, "table", Vec3(-1.0, 2.0, 0.4), Vec3(1.6, 0.8, 0.75), so3::Exp(Vec3(0, 0, 0.6))),
          gt_obj(3, "tv", Vec3(0.5, -1.5, 1.1), Vec3(0.9, 0.1, 0.55), so3::Exp(Vec3(0.2, -0.1, 2.3)))};
}

std::vector<EstObject> perfect_map(const std::vector<GtObject>& gt) {
  std::vector<EstObject> est;
  for (const auto& g : gt)
    est.push_back(est_obj(g.instance * 10, g.label.c_str(), g.c, 0.5 * g.d, 5 + g.instance, g.R));
  return est;
}

}  // namespace

TEST_CASE("Horn alignment recovers a known rigid transform of a trajectory", "[eval][ate]") {
  const auto gt = make_path(60);
  const Pose T = some_transform();  // est frame <- gt frame
  std::vector<TimedPose> est;
  for (const auto& p : gt) est.push_back({p.t_ns + 4'000'000, T * p.pose, 0});  // 4 ms clock offset
  Pose align;
  const double rmse = ate_rmse(est, gt, &align);
  REQUIRE(rmse >= 0.0);
  REQUIRE(rmse < 1e-9);
  const Pose expected = T.inverse();  // gt frame <- est frame
  REQUIRE((align.R - expected.R).norm() < 1e-9);
  REQUIRE((align.t - expected.t).norm() < 1e-9);
  const AteStats s = ate(est, gt);
  REQUIRE(s.pairs == gt.size());
}

TEST_CASE("ATE equals the RMSE of a zero-mean, alignment-neutral noise pattern", "[eval][ate]") {
  // Poses come in pairs at the same place; the pair's noise is +n_k and -n_k,
  // so the noise has zero mean and zero cross-covariance with the path: the
  // best alignment is the exact inverse of T and the ATE is the noise RMSE.
  const auto base = make_path(40);
  std::vector<TimedPose> gt, est;
  std::vector<Vec3> noise;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const Pose T = some_transform();
  for (std::size_t k = 0; k < base.size(); ++k) {
    const Vec3 n(u(rng), u(rng), u(rng));
    for (int sgn : {1, -1}) {
      TimedPose g = base[k];
      g.t_ns = 10'000'000'000 + 50'000'000 * static_cast<std::int64_t>(gt.size());
      gt.push_back(g);
      TimedPose e = g;
      e.pose.t = T * (g.pose.t + static_cast<double>(sgn) * n);
      est.push_back(e);
      noise.push_back(static_cast<double>(sgn) * n);
    }
  }
  double sq = 0;
  for (const auto& n : noise) sq += n.squaredNorm();
  const double expected = std::sqrt(sq / static_cast<double>(noise.size()));
  Pose align;
  const double rmse = ate_rmse(est, gt, &align);
  REQUIRE(expected > 0.01);
  REQUIRE(std::fabs(rmse - expected) < 1e-9);
  REQUIRE((align.R - T.inverse().R).norm() < 1e-9);
}

TEST_CASE("horn_align agrees with Eigen::umeyama (no scale) on noisy points", "[eval][ate]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 0.2);
  const Pose T = some_transform();
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t n = 3 + static_cast<std::size_t>(trial) * 7;
    std::vector<Vec3> src, dst;
    Eigen::Matrix3Xd S(3, n), D(3, n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 p(3.0 * nd(rng), 2.0 * nd(rng), nd(rng));
      src.push_back(p);
      dst.push_back(T * p + Vec3(nd(rng), nd(rng), nd(rng)) * 0.1);
      S.col(static_cast<Eigen::Index>(i)) = src.back();
      D.col(static_cast<Eigen::Index>(i)) = dst.back();
    }
    Pose A;
    REQUIRE(horn_align(src, dst, &A));
    const Mat4 U = Eigen::umeyama(S, D, false);
    REQUIRE((A.R - U.topLeftCorner<3, 3>()).norm() < 1e-9);
    REQUIRE((A.t - U.topRightCorner<3, 1>()).norm() < 1e-9);
  }
  Pose A;
  REQUIRE(!horn_align({Vec3::Zero(), Vec3::Ones()}, {Vec3::Zero(), Vec3::Ones()}, &A));
}

TEST_CASE("ATE uses associate.py's window and needs 3 pairs", "[eval][ate]") {
  std::vector<TimedPose> gt(4), est(4);
  const std::int64_t tg[] = {1'000'000'000, 1'100'000'000, 1'200'000'000, 1'300'000'000};
  // 1.005 pairs with 1.00; 1.012 is left (1.00 taken, 1.10 too far); 1.19
  // pairs with 1.20; 1.35 is 0.05 s from everything.
  const std::int64_t te[] = {1'005'000'000, 1'012'000'000, 1'190'000'000, 1'350'000'000};
  for (std::size_t i = 0; i < 4; ++i) {
    gt[i].t_ns = tg[i];
    est[i].t_ns = te[i];
    gt[i].pose.t = Vec3(static_cast<double>(i), 0.5 * static_cast<double>(i * i), 0.0);
    est[i].pose = gt[i].pose;
  }
  REQUIRE(ate(est, gt).pairs == 2);
  Pose align;
  REQUIRE(ate_rmse(est, gt, &align) == -1.0);  // fewer than 3 pairs
  REQUIRE(ate(est, gt, 0.1).pairs == 4);
  REQUIRE(ate_rmse(est, gt, &align, 0.1) >= 0.0);
}

TEST_CASE("hungarian_assign: maximum cardinality, then minimum cost (vs brute force)", "[eval][match]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t rows = 1 + static_cast<std::size_t>(trial % 5), cols = 1 + static_cast<std::size_t>((trial / 5) % 5);
    std::vector<double> c(rows * cols);
    std::vector<char> ok(rows * cols);
    for (std::size_t k = 0; k < c.size(); ++k) {
      c[k] = u(rng);
      ok[k] = u(rng) < 3.5;
    }
    const auto a = hungarian_assign(c, ok, rows, cols);
    int pairs = 0;
    double total = 0;
    std::vector<char> colused(cols, 0);
    for (std::size_t r = 0; r < rows; ++r) {
      if (a[r] < 0) continue;
      const std::size_t j = static_cast<std::size_t>(a[r]);
      REQUIRE(ok[r * cols + j]);
      REQUIRE(!colused[j]);
      colused[j] = 1;
      ++pairs;
      total += c[r * cols + j];
    }
    // Brute force over every partial assignment (rows map to a column or -1).
    int best_pairs = -1;
    double best_total = 0;
    std::vector<int> cur(rows, -1);
    std::vector<char> used(cols, 0);
    std::function<void(std::size_t, int, double)> rec = [&](std::size_t r, int np, double tot) {
      if (r == rows) {
        if (np > best_pairs || (np == best_pairs && tot < best_total)) {
          best_pairs = np;
          best_total = tot;
        }
        return;
      }
      rec(r + 1, np, tot);
      for (std::size_t j = 0; j < cols; ++j) {
        if (used[j] || !ok[r * cols + j]) continue;
        used[j] = 1;
        rec(r + 1, np + 1, tot + c[r * cols + j]);
        used[j] = 0;
      }
    };
    rec(0, 0, 0.0);
    REQUIRE(pairs == best_pairs);
    REQUIRE(std::fabs(total - best_total) < 1e-9);
  }
}

TEST_CASE("TP/FP/FN with the gate and label compatibility", "[eval][match]") {
  const Vec3 d(0.5, 0.5, 0.5), a(0.25, 0.25, 0.25);
  const std::vector<GtObject> gt = {gt_obj(1, "chair", Vec3(0, 0, 0), d), gt_obj(2, "Dining_Table", Vec3(2, 0, 0), d),
                                    gt_obj(3, "tv", Vec3(0, 3, 0), d), gt_obj(4, "cabinet", Vec3(5, 0, 0), d)};
  const std::vector<EstObject> est = {
      est_obj(7, "chair", Vec3(0.3, 0, 0), a),          // TP for gt 1 (the nearer of two chairs)
      est_obj(8, "chair", Vec3(-0.1, 0, 0), a),         // ...this one is nearer: it wins gt 1
      est_obj(9, "dining table", Vec3(2, 1.5, 0), a),   // 1.5 m from gt 2: inside gate 2, outside gate 1
      est_obj(10, "chair", Vec3(0, 3.05, 0), a),        // at the tv, label incompatible
      est_obj(11, "suitcase", Vec3(5.05, 0, 0), a)};    // the detector's name of a cabinet: similar only
  SECTION("exact labels, gate 1 m") {
    EvalOptions o;
    o.gate_m = 1.0;
    EvalResult r;
    evaluate_objects(est, gt, o, &r);
    REQUIRE(r.tp == 1);
    REQUIRE(r.matches[0].est_id == 8);
    REQUIRE(r.matches[0].gt_instance == 1);
    REQUIRE(r.fp == 4);
    REQUIRE(r.fp_ids == std::vector<long>{7, 9, 10, 11});
    REQUIRE(r.fn == 3);
    REQUIRE(r.fn_instances == std::vector<long>{2, 3, 4});
  }
  SECTION("similar labels, gate 2 m") {
    EvalOptions o;
    o.gate_m = 2.0;
    o.label_compat = LabelCompat::kSimilar;
    EvalResult r;
    evaluate_objects(est, gt, o, &r);
    REQUIRE(r.tp == 3);
    REQUIRE(r.fp_ids == std::vector<long>{7, 10});
    REQUIRE(r.fn_instances == std::vector<long>{3});
    REQUIRE(r.matches[1].est_id == 9);
    REQUIRE(r.matches[1].gt_instance == 2);
    REQUIRE(std::fabs(r.matches[1].centroid_dist_m - 1.5) < 1e-12);
    REQUIRE(r.matches[2].est_id == 11);
    REQUIRE(r.matches[2].gt_instance == 4);
    REQUIRE(std::fabs(r.precision - 3.0 / 5.0) < 1e-12);
    REQUIRE(std::fabs(r.recall - 3.0 / 4.0) < 1e-12);
  }
  REQUIRE(labels_compatible("TV", "tvmonitor", LabelCompat::kSimilar));
  REQUIRE(!labels_compatible("TV", "tvmonitor", LabelCompat::kExact));
  REQUIRE(!labels_compatible("chair", "table", LabelCompat::kSimilar));
  REQUIRE(normalize_label("  Potted__Plant ") == "potted plant");
}

TEST_CASE("size error is the L2 norm of sorted full extents", "[eval][match]") {
  const GtObject g = gt_obj(1, "box", Vec3::Zero(), Vec3(0.4, 1.0, 0.2));
  // Same box described with permuted axes: no size error.
  REQUIRE(size_error(est_obj(1, "box", Vec3::Zero(), Vec3(0.5, 0.1, 0.2)), g) < 1e-15);
  // Sorted: est (0.2, 0.6, 1.2) vs gt (0.2, 0.4, 1.0).
  const double e = size_error(est_obj(1, "box", Vec3::Zero(), Vec3(0.6, 0.1, 0.3)), g);
  REQUIRE(std::fabs(e - std::sqrt(0.2 * 0.2 + 0.2 * 0.2)) < 1e-12);
}

TEST_CASE("a map identical to the ground truth: IoU 1, no centroid or size error", "[eval][files]") {
  const std::string run = make_temp_dir("objslam_eval"), ds = make_temp_dir("objslam_eval");
  const auto gt = scene();
  write_file(ds + "/objects.csv", objects_csv(gt));
  write_file(run + "/map.csv", map_csv(perfect_map(gt)));
  std::string traj;
  for (const auto& p : make_path(30)) traj += tum_line(p);
  write_file(run + "/trajectory.txt", traj);
  write_file(ds + "/groundtruth.txt", "# timestamp tx ty tz qx qy qz qw\n" + traj);
  Diagnostics diag;
  const EvalResult r = evaluate(run, ds, EvalOptions{}, diag);
  INFO(diag_text(diag));
  REQUIRE(r.ok);
  REQUIRE(r.tp == gt.size());
  REQUIRE(r.fp == 0);
  REQUIRE(r.fn == 0);
  REQUIRE(std::fabs(r.iou3d_mean - 1.0) < 1e-6);
  REQUIRE(r.centroid_err_mean_m < 1e-9);
  REQUIRE(r.size_err_mean_m < 1e-9);
  REQUIRE(r.ate.valid);
  REQUIRE(r.ate.rmse < 1e-6);
  REQUIRE(!r.map_aligned);
  const std::string j = eval_json(r);
  for (const char* key : {"\"tp\"", "\"fp\"", "\"fn\"", "\"iou3d_mean\"", "\"centroid_err_mean_m\"",
                          "\"size_err_mean_m\"", "\"ate_rmse_m\"", "\"objects\""})
    REQUIRE(j.find(key) != std::string::npos);
}

TEST_CASE("a map in the odometry frame is aligned when summary.json says so", "[eval][files]") {
  const std::string run = make_temp_dir("objslam_eval"), ds = make_temp_dir("objslam_eval");
  const auto gt = scene();
  const Pose T = some_transform();  // run frame <- gt frame
  write_file(ds + "/objects.csv", objects_csv(gt));
  std::vector<EstObject> est = perfect_map(gt);
  for (auto& e : est) e = transformed(e, T);
  write_file(run + "/map.csv", map_csv(est));
  std::string tg, te;
  for (const auto& p : make_path(30)) {
    tg += tum_line(p);
    te += tum_line({p.t_ns, T * p.pose, 0});
  }
  write_file(ds + "/groundtruth.txt", tg);
  write_file(run + "/trajectory.txt", te);
  SECTION("auto, run frame is not the ground truth's") {
    write_file(run + "/summary.json", "{\"trajectory_frame\": \"odometry\", \"frames\": 30}\n");
    Diagnostics diag;
    const EvalResult r = evaluate(run, ds, EvalOptions{}, diag);
    REQUIRE(r.ok);
    REQUIRE(r.map_aligned);
    REQUIRE(r.tp == gt.size());
    REQUIRE(std::fabs(r.iou3d_mean - 1.0) < 1e-6);
    REQUIRE(r.centroid_err_mean_m < 1e-6);
  }
  SECTION("auto, the runner's key says the outputs are in the ground-truth frame") {
    write_file(run + "/summary.json", "{\"frame\": \"groundtruth\"}\n");
    Diagnostics diag;
    const EvalResult r = evaluate(run, ds, EvalOptions{}, diag);
    REQUIRE(r.ok);
    REQUIRE(!r.map_aligned);
    REQUIRE(r.tp == 0);
    REQUIRE(eval_json(r).find("\"iou3d_mean\": null") != std::string::npos);
  }
  SECTION("--align-map forces it, --no-align-map forbids it") {
    write_file(run + "/summary.json", "{\"frame\": \"odometry\"}\n");
    EvalOptions o;
    o.align_map = AlignMap::kNo;
    Diagnostics diag;
    REQUIRE(evaluate(run, ds, o, diag).tp == 0);
    std::remove((run + "/summary.json").c_str());
    o.align_map = AlignMap::kYes;
    const EvalResult r = evaluate(run, ds, o, diag);
    REQUIRE(r.map_aligned);
    REQUIRE(r.tp == gt.size());
  }
  SECTION("auto without summary.json: detected from the trajectories") {
    Diagnostics diag;
    const EvalResult r = evaluate(run, ds, EvalOptions{}, diag);
    REQUIRE(r.map_aligned);
    REQUIRE(r.ate.rmse_unaligned > 1.0);
    REQUIRE(r.tp == gt.size());
  }
}

TEST_CASE("a noisy trajectory already in the ground-truth frame does not move the map", "[eval][files]") {
  const std::string run = make_temp_dir("objslam_eval"), ds = make_temp_dir("objslam_eval");
  const auto gt = scene();
  write_file(ds + "/objects.csv", objects_csv(gt));
  write_file(run + "/map.csv", map_csv(perfect_map(gt)));
  write_file(run + "/summary.json", "{\"frame\": \"odometry\"}\n");
  std::string tg, te;
  std::size_t k = 0;
  for (const auto& p : make_path(30)) {
    tg += tum_line(p);
    TimedPose q = p;
    q.pose.t += Vec3(0.01 * std::sin(0.7 * static_cast<double>(k)), 0.004 * static_cast<double>(k % 3), 0.02);
    te += tum_line(q);
    ++k;
  }
  write_file(ds + "/groundtruth.txt", tg);
  write_file(run + "/trajectory.txt", te);
  Diagnostics diag;
  const EvalResult r = evaluate(run, ds, EvalOptions{}, diag);
  REQUIRE(r.ok);
  REQUIRE(r.ate.valid);
  REQUIRE(r.ate.rmse < r.ate.rmse_unaligned);
  REQUIRE(r.ate.rmse_unaligned < r.ate.rmse + 0.05);
  REQUIRE(!r.map_aligned);
  REQUIRE(std::fabs(r.iou3d_mean - 1.0) < 1e-6);
  EvalOptions force;
  force.align_map = AlignMap::kYes;
  const EvalResult f = evaluate(run, ds, force, diag);
  REQUIRE(f.map_aligned);
  REQUIRE(f.centroid_err_mean_m > 1e-4);  // the fitted alignment moves the objects
}

TEST_CASE("malformed map.csv is reported with file:line", "[eval][files]") {
  const std::string run = make_temp_dir("objslam_eval");
  const std::string p = run + "/map.csv";
  write_file(p,
        "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations\n"
        "1,chair,0,0,0,0.2,0.2,0.4,1,0,0,0,5\n"
        "2,table,abc,0,0,0.2,0.2,0.4,1,0,0,0,5\n"
        "\n"
        "3,table,0,0,0,0.2,-0.2,0.4,1,0,0,0,5\n"
        "4,table,0,0,0,0.2,0.2,0.4,1,0,0\n"
        "5,tv,1,1,1,0.2,0.2,0.4,0,0,0,0,5\n");
  Diagnostics diag;
  std::vector<EstObject> est;
  REQUIRE(read_map_csv(p, est, diag));
  REQUIRE(est.size() == 1);
  REQUIRE(est[0].id == 1);
  REQUIRE(diag.errors() == 4);
  const auto& it = diag.items();
  REQUIRE(it[0].str().rfind(p + ":3: error:", 0) == 0);
  REQUIRE(it[0].message.find("cx") != std::string::npos);
  REQUIRE(it[1].line == 5);
  REQUIRE(it[2].line == 6);
  REQUIRE(it[3].line == 7);

  Diagnostics d2;
  write_file(p, "id,label,cx,cy,cz\n1,chair,0,0,0\n");
  std::vector<EstObject> e2;
  REQUIRE(!read_map_csv(p, e2, d2));
  REQUIRE(d2.items().at(0).line == 1);
  REQUIRE(d2.items().at(0).message.find("'ax'") != std::string::npos);

}

TEST_CASE("IoU error over time from map_history.csv", "[eval][files]") {
  const std::string run = make_temp_dir("objslam_eval"), ds = make_temp_dir("objslam_eval");
  const auto gt = scene();
  const auto est = perfect_map(gt);
  write_file(ds + "/objects.csv", objects_csv(gt));
  write_file(run + "/map.csv", map_csv(est));
  // History of est[0] (id 10) and est[2] (id 30): an early, too-large
  // estimate (every semi-axis doubled: IoU = 1/8) and later the exact one.
  std::string h = "t,id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations\n";
  for (double t : {5.0, 6.5}) {
    for (std::size_t k : {std::size_t{0}, std::size_t{2}}) {
      EstObject e = est[k];
      if (t == 5.0) e.a *= 2.0;
      const std::string row = map_csv({e});
      h += fmt(t) + "," + row.substr(row.find('\n') + 1);
    }
  }
  write_file(run + "/map_history.csv", h);
  EvalOptions o;
  o.curve_objects = 1;  // the one with the most observations: id 30 (8 obs)
  Diagnostics diag;
  const EvalResult r = evaluate(run, ds, o, diag);
  REQUIRE(r.ok);
  REQUIRE(r.curves.size() == 1);
  const IouCurve& c = r.curves[0];
  REQUIRE(c.est_id == 30);
  REQUIRE(c.gt_instance == 3);
  REQUIRE(c.dt_s.size() == 2);
  REQUIRE(c.dt_s[0] == 0.0);
  REQUIRE(std::fabs(c.dt_s[1] - 1.5) < 1e-12);
  REQUIRE(std::fabs(c.iou_err[0] - (1.0 - 1.0 / 8.0)) < 1e-6);
  REQUIRE(std::fabs(c.iou_err[1]) < 1e-6);
  const std::string csv = curves_csv(r);
  REQUIRE(csv.rfind("id,gt_instance,label,dt_s,iou,iou_err\n30,3,tv,0.000000,", 0) == 0);
  // The trend uses the most observed TPs with a history (both, although one
  // curve was asked for): first second 1 - 1/8 each, last 0 each.
  REQUIRE(r.iou_trend.valid);
  REQUIRE(r.iou_trend.objects == 2);
  REQUIRE(std::fabs(r.iou_trend.first_second - 7.0 / 8.0) < 1e-6);
  REQUIRE(std::fabs(r.iou_trend.last) < 1e-6);
  REQUIRE(std::fabs(r.iou_trend.ratio()) < 1e-6);
  REQUIRE(eval_json(r).find("\"iou_error_trend\"") != std::string::npos);
  // Without map_history.csv there is no trend (JSON null).
  std::filesystem::remove(run + "/map_history.csv");
  Diagnostics d2;
  const EvalResult r2 = evaluate(run, ds, o, d2);
  REQUIRE_FALSE(r2.iou_trend.valid);
  REQUIRE(eval_json(r2).find("\"iou_error_trend\": null") != std::string::npos);
}
