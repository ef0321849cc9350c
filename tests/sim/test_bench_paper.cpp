// `objslam bench paper` in a minimal configuration (every table on the tiny
// scene, 2 seeds, a 60-frame latency run, no real data): the report and the
// CSVs exist, their numbers are finite, and they agree with what each run's
// eval.json / timing.csv / an independent re-evaluation say.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "objslam/core/capacity.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/eval/eval.hpp"
#include "objslam/sim/experiment.hpp"
#include "objslam/sim/importers.hpp"
#include "objslam/sim/llm_eval.hpp"
#include "objslam/sim/objects.hpp"
#include "objslam/sim/synth.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace objslam;
using namespace objslam::sim;
using namespace objslam::eval;

using objslam::test::slurp;

namespace {

/// Rows of a CSV as header-name -> cell maps (quotes handled).
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells(1);
    bool q = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (q) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
        else if (c == '"') q = false;
        else cells.back() += c;
      } else if (c == '"') {
        q = true;
      } else if (c == ',') {
        cells.emplace_back();
      } else {
        cells.back() += c;
      }
    }
    lines.push_back(cells);
  }
  std::vector<std::map<std::string, std::string>> rows;
  if (lines.empty()) return rows;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    REQUIRE(lines[r].size() == lines[0].size());
    std::map<std::string, std::string> m;
    for (std::size_t c = 0; c < lines[0].size(); ++c) m[lines[0][c]] = lines[r][c];
    rows.push_back(m);
  }
  return rows;
}

double number(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  REQUIRE(it != row.end());
  INFO(key << " = '" << it->second << "'");
  REQUIRE(!it->second.empty());
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  REQUIRE(*end == '\0');
  REQUIRE(std::isfinite(v));
  return v;
}

double json_number(const JsonValue& doc, const std::string& key) {
  const JsonValue* v = doc.get(key);
  REQUIRE(v != nullptr);
  REQUIRE(v->type == JsonValue::Type::kNumber);
  return v->number;
}

}  // namespace

TEST_CASE("bench paper: minimal configuration writes a report whose numbers come from the runs", "[bench]") {
  const std::string out =
      (fs::temp_directory_path() / ("objslam_test_bench_paper_" + std::to_string(::getpid()))).string();
  fs::remove_all(out);
  PaperBenchOptions opt;
  opt.out = out;
  opt.tum_scenes = {"tiny"};
  opt.ablation_scenes = {"tiny"};
  opt.sparse_scene = "tiny";
  opt.long_scene = "tiny";
  opt.seeds = 2;
  opt.frames_scale = 1;
  opt.long_frames = 60;
  opt.shared_dir = "";  // real data skipped
  opt.real_seeds = 1;   // one drift seed for the synthetic drift study (and fr2_desk, skipped here)
  Diagnostics diag;
  PaperBenchResult res;
  const bool ok = run_paper_bench(opt, diag, &res);
  INFO([&] {
    std::string s;
    for (const auto& d : diag.items()) s += d.str() + "\n";
    return s;
  }());
  REQUIRE(ok);
  REQUIRE(res.failed == 0);
  // 4 prior modes + 2 seeds x (online, batch) x (none, full) + 2 short-arc
  // seeds x (none, full) + the long run + 1 drift seed x (full, none).
  REQUIRE(res.runs == 4 + 8 + 4 + 1 + 2);

  for (const char* f : {"report.md", "table1.csv", "drift.csv", "table2.csv", "table3.csv", "table3_runs.csv", "table3_short.csv", "table4.csv",
                        "runtime.csv", "latency.csv", "latency_long.csv", "latency_deciles.csv", "priors_eval.csv",
                        "priors_eval_categories.csv", "real.csv", "topdown_tiny_full.png", "topdown_tiny_none.png",
                        "iou_error_tiny.png", "latency_long.png", "latency_tum.png"}) {
    INFO(f);
    REQUIRE(fs::is_regular_file(out + "/" + f));
    REQUIRE(fs::file_size(out + "/" + f) > 0);
  }
  const std::string report = slurp(out + "/report.md");
  REQUIRE(report == res.report);
  REQUIRE(report.find("Table I analogue") != std::string::npos);
  REQUIRE(report.find("Table III analogue") != std::string::npos);
  REQUIRE(report.find("Skipped: no shared data folder given") != std::string::npos);
  // The synthetic drift study: its own odometry.txt, drifting (ratio defined).
  REQUIRE(report.find("Synthetic scenes with the fr2_desk drift model") != std::string::npos);
  const auto dr = read_csv(out + "/drift.csv");
  REQUIRE(dr.size() == 2);
  for (const auto& row : dr) {
    REQUIRE(row.at("scene") == "tiny");
    REQUIRE(std::stod(row.at("odometry_ate_rmse_m")) > 1e-4);
    REQUIRE(std::isfinite(std::stod(row.at("ratio"))));
  }

  // Table I: one row per prior mode (none, full), consistent with each run's
  // eval.json and with an independent evaluation of the run folder.
  const auto t1 = read_csv(out + "/table1.csv");
  REQUIRE(t1.size() == 2);
  std::map<std::string, std::map<std::string, std::string>> t1_by_priors;
  for (const auto& row : t1) {
    t1_by_priors[row.at("priors")] = row;
    const std::string run_dir = out + "/" + row.at("run_dir");
    const std::string ds = out + "/" + row.at("dataset");
    JsonValue doc;
    std::string err;
    REQUIRE(parse_json(slurp(run_dir + "/eval.json"), doc, err));
    REQUIRE(number(row, "tp") == json_number(doc, "tp"));
    REQUIRE(number(row, "fp") == json_number(doc, "fp"));
    REQUIRE(number(row, "fn") == json_number(doc, "fn"));
    REQUIRE(number(row, "tp") > 0);
    REQUIRE(number(row, "iou3d") == Approx(json_number(doc, "iou3d_mean")).margin(1e-6));
    REQUIRE(number(row, "centroid_err_m") == Approx(json_number(doc, "centroid_err_mean_m")).margin(1e-6));
    REQUIRE(number(row, "size_err_m") == Approx(json_number(doc, "size_err_mean_m")).margin(1e-6));
    REQUIRE(number(row, "ate_rmse_m") == Approx(json_number(doc, "ate_rmse_m")).margin(1e-6));
    const double iou = number(row, "iou3d");
    REQUIRE(iou > 0);
    REQUIRE(iou <= 1);

    Diagnostics d2;
    const EvalResult again = evaluate(run_dir, ds, EvalOptions{}, d2);
    REQUIRE(again.ok);
    REQUIRE(number(row, "gt_objects") == static_cast<double>(again.tp + again.fn));
    REQUIRE(number(row, "iou3d") == Approx(again.iou3d_mean).margin(1e-6));

    // The odometry input's ATE, recomputed from the dataset's files.
    std::vector<TimedPose> odo, gt;
    REQUIRE(read_tum_trajectory(ds + "/odometry.txt", odo, d2));
    REQUIRE(read_tum_trajectory(ds + "/groundtruth.txt", gt, d2));
    const AteStats a = ate(odo, gt);
    REQUIRE(a.valid);
    REQUIRE(number(row, "odometry_ate_rmse_m") == Approx(a.rmse).margin(1e-6));
  }
  REQUIRE(t1_by_priors.count("none") == 1);
  REQUIRE(t1_by_priors.count("full") == 1);

  // Table II repeats Table I's counts.
  const auto t2 = read_csv(out + "/table2.csv");
  REQUIRE(t2.size() == 2);
  for (const auto& row : t2) {
    const auto& r1 = t1_by_priors.at(row.at("priors"));
    for (const char* k : {"tp", "fp", "fn", "gt_objects"}) REQUIRE(number(row, k) == number(r1, k));
  }

  // Table IV: N/O/S/F; N and F are Table I's runs.
  const auto t4 = read_csv(out + "/table4.csv");
  REQUIRE(t4.size() == 4);
  std::vector<std::string> letters;
  for (const auto& row : t4) {
    letters.push_back(row.at("ablation"));
    if (row.at("priors") == "none" || row.at("priors") == "full") {
      const auto& r1 = t1_by_priors.at(row.at("priors"));
      REQUIRE(row.at("run_dir") == r1.at("run_dir"));
      REQUIRE(number(row, "iou3d") == number(r1, "iou3d"));
    } else {
      JsonValue doc;
      std::string err;
      REQUIRE(parse_json(slurp(out + "/" + row.at("run_dir") + "/eval.json"), doc, err));
      REQUIRE(number(row, "tp") == json_number(doc, "tp"));
      if (number(row, "tp") > 0)
        REQUIRE(number(row, "iou3d") == Approx(json_number(doc, "iou3d_mean")).margin(1e-6));
    }
  }
  REQUIRE(letters == std::vector<std::string>{"N", "O", "S", "F"});

  // Table III: the aggregate is the mean over the per-seed rows.
  const auto runs = read_csv(out + "/table3_runs.csv");
  REQUIRE(runs.size() == 8);
  const auto t3 = read_csv(out + "/table3.csv");
  REQUIRE(t3.size() == 4);
  for (const auto& agg : t3) {
    double sum_iou = 0, sum_c = 0;
    std::size_t n = 0, with_tp = 0, tp = 0;
    for (const auto& r : runs) {
      if (r.at("solver") != agg.at("solver") || r.at("priors") != agg.at("priors")) continue;
      ++n;
      JsonValue doc;
      std::string err;
      REQUIRE(parse_json(slurp(out + "/" + r.at("run_dir") + "/eval.json"), doc, err));
      REQUIRE(number(r, "tp") == json_number(doc, "tp"));
      tp += static_cast<std::size_t>(number(r, "tp"));
      if (number(r, "tp") == 0) continue;
      ++with_tp;
      REQUIRE(number(r, "iou3d") == Approx(json_number(doc, "iou3d_mean")).margin(1e-6));
      sum_iou += number(r, "iou3d");
      sum_c += number(r, "centroid_err_m");
    }
    REQUIRE(n == 2);
    REQUIRE(number(agg, "seeds") == 2);
    REQUIRE(number(agg, "tp") == static_cast<double>(tp));
    REQUIRE(with_tp > 0);
    REQUIRE(number(agg, "seeds_with_tp") == static_cast<double>(with_tp));
    REQUIRE(number(agg, "iou3d_mean") == Approx(sum_iou / static_cast<double>(with_tp)).margin(1e-5));
    REQUIRE(number(agg, "centroid_err_mean_m") == Approx(sum_c / static_cast<double>(with_tp)).margin(1e-5));
    REQUIRE(number(agg, "iou3d_std") >= 0);
  }

  // Short arcs: every ground-truth object is counted once by its detected
  // frames, and the recovered ones among those seen twice are TPs.
  REQUIRE(report.find("Sparse short arcs") != std::string::npos);
  const auto sh = read_csv(out + "/table3_short.csv");
  REQUIRE(sh.size() == 4);
  for (const auto& r : sh) {
    JsonValue doc;
    std::string err;
    REQUIRE(parse_json(slurp(out + "/" + r.at("run_dir") + "/eval.json"), doc, err));
    REQUIRE(number(r, "tp") == json_number(doc, "tp"));
    REQUIRE(number(r, "gt_objects") == json_number(doc, "tp") + json_number(doc, "fn"));
    REQUIRE(number(r, "seen_0_frames") + number(r, "seen_1_frame") + number(r, "seen_2plus_frames") ==
            number(r, "gt_objects"));
    REQUIRE(number(r, "tp_seen_2plus") <= number(r, "tp"));
    REQUIRE(number(r, "tp_seen_2plus") <= number(r, "seen_2plus_frames"));
    REQUIRE(number(r, "seen_2plus_frames") > 0);
  }

  // Runtime: latency.csv's core mean equals the mean of the run's timing.csv
  // association + optimisation columns (printed with 3 decimals).
  const auto lat = read_csv(out + "/latency.csv");
  REQUIRE(lat.size() == 2);  // tiny (ours) + the long run
  for (const auto& row : lat) {
    const auto timing = read_csv(out + "/" + row.at("run_dir") + "/timing.csv");
    REQUIRE(!timing.empty());
    REQUIRE(number(row, "frames") == static_cast<double>(timing.size()));
    double core = 0, total = 0;
    for (const auto& t : timing) {
      core += number(t, "association") + number(t, "optimisation");
      total += number(t, "total");
    }
    core /= static_cast<double>(timing.size());
    total /= static_cast<double>(timing.size());
    REQUIRE(number(row, "core_mean_ms") == Approx(core).margin(2e-3));
    REQUIRE(number(row, "fps") == Approx(1000.0 / total).epsilon(0.01));
    REQUIRE(number(row, "core_p99_ms") >= number(row, "core_p50_ms"));
    REQUIRE(number(row, "core_max_ms") >= number(row, "core_p99_ms"));
    REQUIRE(number(row, "last_over_first") > 0);
  }
  const auto lat_long = read_csv(out + "/latency_long.csv");
  REQUIRE(lat_long.size() == 60);
  double long_core_sum = 0;
  for (const auto& row : lat_long) {
    REQUIRE(number(row, "total_ms") >= number(row, "core_ms"));
    long_core_sum += number(row, "core_ms");
  }
  // Ten consecutive parts covering every frame; their frame-weighted means
  // give back the overall mean.
  const auto dec = read_csv(out + "/latency_deciles.csv");
  REQUIRE(dec.size() == 10);
  double covered = 0, weighted = 0;
  for (const auto& row : dec) {
    REQUIRE(number(row, "first_frame") == covered);
    covered += number(row, "frames");
    weighted += number(row, "frames") * number(row, "core_mean_ms");
    REQUIRE(number(row, "core_p99_ms") >= 0);
  }
  REQUIRE(covered == 60);
  REQUIRE(weighted == Approx(long_core_sum).margin(1e-4));
  const auto stages = read_csv(out + "/runtime.csv");
  REQUIRE(stages.size() >= 2 * 5);  // odometry, detection, association, optimisation, total per run
  for (const auto& row : stages) REQUIRE(number(row, "p99_ms") >= 0);

  // Priors evaluation of the sparse group, recomputed from its datasets.
  const auto pe = read_csv(out + "/priors_eval.csv");
  REQUIRE(pe.size() == 2);
  REQUIRE(pe[0].at("group") == "tiny");
  std::vector<ObjectRow> objs;
  for (int s = 1; s <= 2; ++s) {
    std::vector<ObjectRow> r;
    Diagnostics d2;
    REQUIRE(read_objects_csv(out + "/data/tiny-s" + std::to_string(s) + "-f30/objects.csv", r, d2));
    objs.insert(objs.end(), r.begin(), r.end());
  }
  PriorsEval expect;
  Diagnostics d3;
  REQUIRE(evaluate_priors(PriorsTable::builtin_coco80(), objs, "objects.csv", expect, d3));
  REQUIRE(number(pe[0], "objects") == static_cast<double>(expect.objects));
  REQUIRE(number(pe[0], "mre") == Approx(expect.mre).margin(1e-6));
  REQUIRE(number(pe[0], "orientation_strict") == Approx(expect.orientation_strict).margin(1e-6));
  REQUIRE(number(pe[0], "orientation_weighted") == Approx(expect.orientation_weighted).margin(1e-6));
  REQUIRE(number(pe[0], "mre") > 0);

  // Real data skipped: header only.
  REQUIRE(read_csv(out + "/real.csv").empty());
  REQUIRE(fs::is_regular_file(out + "/real_fr2.csv"));
  REQUIRE(read_csv(out + "/real_fr2.csv").empty());
  REQUIRE(read_csv(out + "/real_fr2_classes.csv").empty());
  REQUIRE(report.find("### fr2_desk") == std::string::npos);
  fs::remove_all(out);
}

TEST_CASE("bench paper: fr2_desk odometry study reports what its runs wrote", "[bench][real]") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string out =
      (fs::temp_directory_path() / ("objslam_test_bench_real_" + std::to_string(::getpid()))).string();
  fs::remove_all(out);
  PaperBenchOptions opt;
  opt.out = out;
  opt.only_real = true;
  opt.real_seeds = 2;
  opt.real_max_frames = 700;
  opt.shared_dir = objslam::test::shared_dir();
  Diagnostics diag;
  PaperBenchResult res;
  const bool ok = run_paper_bench(opt, diag, &res);
  INFO([&] {
    std::string s;
    for (const auto& d : diag.items()) s += d.str() + "\n";
    return s;
  }());
  REQUIRE(ok);
  // fr3_cabinet gt (no VO given) + 2 priors x (gt, file-gt, drift seeds 1 and 2).
  REQUIRE(res.runs == 1 + 2 * 4);

  std::vector<TimedPose> gt;
  Diagnostics d0;
  REQUIRE(read_tum_trajectory(opt.shared_dir + "/data/tum_fr2_desk/groundtruth.txt", gt, d0));
  const auto rows = read_csv(out + "/real_fr2.csv");
  REQUIRE(rows.size() == 8);
  const auto classes = read_csv(out + "/real_fr2_classes.csv");
  std::map<std::string, std::map<std::string, std::string>> by_key;
  for (const auto& row : rows) {
    const std::string key = row.at("odometry") + row.at("seed") + "-" + row.at("priors");
    INFO(key);
    by_key[key] = row;
    const std::string run_dir = out + "/" + row.at("run_dir");
    const std::string ds = out + "/" + row.at("dataset");
    REQUIRE(number(row, "paper_objects") == 29);
    REQUIRE(number(row, "landmark_capacity") == static_cast<double>(cap::kMaxLandmarks));
    REQUIRE(number(row, "landmarks") <= number(row, "landmark_capacity"));
    REQUIRE(number(row, "frames") == 700);
    // Landmarks = map.csv rows, per-class counts add up to them.
    std::vector<EstObject> map;
    Diagnostics d1;
    REQUIRE(read_map_csv(run_dir + "/map.csv", map, d1));
    REQUIRE(number(row, "landmarks") == static_cast<double>(map.size()));
    REQUIRE(!map.empty());
    std::map<std::string, int> per_class;
    for (const auto& m : map) ++per_class[m.label];
    std::map<std::string, int> listed;
    for (const auto& c : classes)
      if (c.at("run_dir") == row.at("run_dir")) listed[c.at("label")] = static_cast<int>(number(c, "landmarks"));
    REQUIRE(listed == per_class);
    // Merges from summary.json.
    JsonValue doc;
    std::string err;
    REQUIRE(parse_json(slurp(run_dir + "/summary.json"), doc, err));
    const JsonValue* counters = doc.get("counters");
    REQUIRE(counters != nullptr);
    REQUIRE(number(row, "merges") == json_number(*counters, "landmarks_merged"));
    // ATE of trajectory.txt; the odometry's at the same frames; the ratio.
    std::vector<TimedPose> traj, odo;
    REQUIRE(read_tum_trajectory(run_dir + "/trajectory.txt", traj, d1));
    const AteStats a = ate(traj, gt);
    REQUIRE(a.valid);
    REQUIRE(number(row, "ate_rmse_m") == Approx(a.rmse).margin(1e-5));
    REQUIRE(number(row, "ate_unaligned_m") == Approx(a.rmse_unaligned).margin(1e-5));
    REQUIRE(a.rmse_unaligned >= a.rmse - 1e-9);  // the alignment minimises the error
    if (row.at("odometry") == "gt") {
      odo = gt;
    } else {
      REQUIRE(read_tum_trajectory(ds + "/odometry.txt", odo, d1));
    }
    std::vector<std::int64_t> te, to;
    for (const auto& p : traj) te.push_back(p.t_ns);
    for (const auto& p : odo) to.push_back(p.t_ns);
    std::vector<TimedPose> at_frames;
    for (const auto& [i, j] : associate(te, to)) at_frames.push_back(odo[j]);
    const AteStats ao = ate(at_frames, gt);
    REQUIRE(ao.valid);
    REQUIRE(number(row, "odometry_ate_m") == Approx(ao.rmse).margin(1e-6));
    if (row.at("odometry") == "drift") {
      REQUIRE(ao.rmse > 0.005);  // the drift shows
      REQUIRE(number(row, "ate_ratio") == Approx(a.rmse / ao.rmse).epsilon(1e-3));
    } else {
      REQUIRE(ao.rmse < 1e-4);
      REQUIRE(row.at("ate_ratio").empty());  // n/a for exact odometry
    }
    // Share of landmarks within 4 m of the nearest camera position.
    std::size_t near = 0;
    for (const auto& m : map) {
      double best = 1e300;
      for (const auto& p : traj) best = std::min(best, (p.pose.t - m.c).norm());
      near += best <= 4.0;
    }
    REQUIRE(number(row, "within_4m_share") == Approx(static_cast<double>(near) / map.size()).margin(1e-3));
  }
  for (const char* k : {"gt-full", "gt-none", "file-gt-full", "file-gt-none", "drift1-full", "drift2-full",
                        "drift1-none", "drift2-none"})
    REQUIRE(by_key.count(k) == 1);
  // The drift datasets' odometry.txt is `synth drift`'s output for that seed.
  for (int seed : {1, 2}) {
    synth::DriftOptions o;
    o.seed = static_cast<std::uint64_t>(seed);
    const std::string again = out + "/again.txt";
    Diagnostics d2;
    REQUIRE(synth::drift_file(opt.shared_dir + "/data/tum_fr2_desk/groundtruth.txt", again, o, d2));
    REQUIRE(slurp(again) == slurp(out + "/real/fr2_desk-drift-s" + std::to_string(seed) + "/odometry.txt"));
  }
  REQUIRE(slurp(out + "/real/fr2_desk-odom-gt/odometry.txt") ==
          slurp(opt.shared_dir + "/data/tum_fr2_desk/groundtruth.txt"));
  const std::string report = slurp(out + "/report.md");
  REQUIRE(report.find("### fr2_desk: landmarks and odometry") != std::string::npos);
  REQUIRE(report.find("topdown_real_fr2_desk_gt_full.png") != std::string::npos);
  for (const char* f : {"topdown_real_fr2_desk_gt_full.png", "topdown_real_fr2_desk_gt_none.png", "real.csv"}) {
    INFO(f);
    REQUIRE(fs::file_size(out + "/" + f) > 0);
  }
  // real.csv keeps one fr2_desk row: the gt / full run.
  std::size_t fr2_rows = 0;
  for (const auto& row : read_csv(out + "/real.csv"))
    if (row.at("sequence") == "fr2_desk") {
      ++fr2_rows;
      REQUIRE(row.at("run_dir") == by_key.at("gt-full").at("run_dir"));
    }
  REQUIRE(fr2_rows == 1);
  fs::remove_all(out);
}
