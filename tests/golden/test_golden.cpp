// Golden-output regression: small generated sequences in fixtures/golden/
// are re-run through the full pipeline (sim runner -> System) and compared
// with the committed map.csv / trajectory.txt. The same files are checked in
// the aarch64 build under qemu. Regenerate with tools/regen_golden.sh (the
// change then shows in review; this test never writes the golden files).
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "objslam/apps/commands.hpp"
#include "objslam/sim/runner.hpp"
#include "test_support.hpp"

using objslam::test::slurp;
using objslam::test::write_file;

namespace {


std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  for (auto& l : split(s, '\n'))
    if (!l.empty()) out.push_back(l);
  return out;
}

std::vector<std::string> golden_cases() {
  std::vector<std::string> out;
  const std::string root = objslam::test::source_dir() + "/fixtures/golden";
  DIR* d = ::opendir(root.c_str());
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n[0] == '.') continue;
    if (objslam::test::path_exists(root + "/" + n + "/expected/map.csv")) out.push_back(root + "/" + n);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

/// Run options of a case: fixtures/golden/<case>/options.txt, one
/// "--option value" pair (or flag) per line.
objslam::sim::RunOptions case_options(const std::string& dir) {
  objslam::sim::RunOptions opt;
  opt.checkpoint_frames = 0;
  opt.write_history = false;
  std::vector<std::string> args{"run"};
  std::istringstream ss(slurp(dir + "/options.txt"));
  std::string tok;
  while (ss >> tok) args.push_back(tok);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  objslam::cli::Parser p("objslam run");
  objslam::apps::add_run_options(p, &opt);
  const objslam::cli::Parser::Result parsed = p.parse(static_cast<int>(argv.size()), argv.data());
  INFO(p.error());
  REQUIRE(parsed == objslam::cli::Parser::Result::kOk);
  return opt;
}

/// Removed when the suite exits (tests/support).
std::string temp_dir(const std::string& tag) { return objslam::test::make_temp_dir("objslam_golden_" + tag); }

/// Compares two CSV-like files cell by cell: non-numeric cells exactly,
/// numeric cells within `tol` (absolute). `sep` is ',' or ' '.
void compare_table(const std::string& expected_path, const std::string& actual_path, char sep, double tol) {
  const auto e = lines(slurp(expected_path));
  const auto a = lines(slurp(actual_path));
  INFO("expected " << expected_path << " vs " << actual_path);
  REQUIRE(!e.empty());
  REQUIRE(e.size() == a.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const auto ce = split(e[i], sep), ca = split(a[i], sep);
    INFO("line " << (i + 1) << ": expected '" << e[i] << "' got '" << a[i] << "'");
    REQUIRE(ce.size() == ca.size());
    for (std::size_t k = 0; k < ce.size(); ++k) {
      char* end1 = nullptr;
      char* end2 = nullptr;
      const double x = std::strtod(ce[k].c_str(), &end1);
      const double y = std::strtod(ca[k].c_str(), &end2);
      const bool num = !ce[k].empty() && *end1 == 0 && !ca[k].empty() && *end2 == 0;
      if (num && ce[k].find('.') != std::string::npos) {
        REQUIRE(std::fabs(x - y) <= tol);
      } else {
        REQUIRE(ce[k] == ca[k]);  // ids, labels, counts, integers: exact
      }
    }
  }
}

/// map.csv compared as geometry: id, label and observations exactly; the
/// centroid within kTolReal; the ellipsoid by its shape matrix
/// M = R diag(a^2) R^T (entries within kTolShape). An ellipsoid has several
/// (R, a) representations (axis order and signs); a near-tie in the
/// gravity-aligned axis choice can pick another one on another
/// architecture while the ellipsoid is the same.
void compare_map(const std::string& expected_path, const std::string& actual_path, double tol_c, double tol_m) {
  const auto e = lines(slurp(expected_path));
  const auto a = lines(slurp(actual_path));
  INFO("expected " << expected_path << " vs " << actual_path);
  REQUIRE(!e.empty());
  REQUIRE(e.size() == a.size());
  REQUIRE(e[0] == a[0]);  // header
  for (std::size_t i = 1; i < e.size(); ++i) {
    const auto ce = split(e[i], ','), ca = split(a[i], ',');
    INFO("line " << (i + 1) << ": expected '" << e[i] << "' got '" << a[i] << "'");
    REQUIRE(ce.size() == ca.size());
    REQUIRE(ce.size() >= 13);
    REQUIRE(ce[0] == ca[0]);    // id
    REQUIRE(ce[1] == ca[1]);    // label
    REQUIRE(ce[12] == ca[12]);  // observations
    for (std::size_t k = 13; k < ce.size(); ++k) REQUIRE(ce[k] == ca[k]);  // instance
    auto num = [](const std::vector<std::string>& c, int k) { return std::strtod(c[static_cast<std::size_t>(k)].c_str(), nullptr); };
    for (int k = 2; k < 5; ++k) REQUIRE(std::fabs(num(ce, k) - num(ca, k)) <= tol_c);
    auto shape = [&](const std::vector<std::string>& c) {
      const Eigen::Quaterniond q(num(c, 8), num(c, 9), num(c, 10), num(c, 11));
      const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
      const Eigen::Vector3d ax(num(c, 5), num(c, 6), num(c, 7));
      return Eigen::Matrix3d(R * ax.cwiseProduct(ax).asDiagonal() * R.transpose());
    };
    const Eigen::Matrix3d Me = shape(ce), Ma = shape(ca);
    INFO("shape matrices differ by " << (Me - Ma).cwiseAbs().maxCoeff());
    REQUIRE((Me - Ma).cwiseAbs().maxCoeff() <= tol_m);
  }
}

}  // namespace

// Per-column tolerance across architectures (x86-64 vs aarch64, both with
// -ffp-contract=off): reals are printed with 6 decimals; libm's sin/cos/acos
// may differ by an ulp between glibc ports, which a few LM iterations can
// amplify to ~1e-6 in a coordinate. 1e-4 m (0.1 mm) and 1e-4 (quaternion
// components) bound that with a wide margin while any real behaviour change
// (a different association, an extra iteration) moves values by far more.
static constexpr double kTolReal = 1e-4;
// Shape matrix entries (m^2): 1e-5 is a 0.1 mm change of a 5 cm semi-axis.
static constexpr double kTolShape = 1e-5;

TEST_CASE("golden sequences reproduce the committed map and trajectory", "[golden]") {
  const auto cases = golden_cases();
  // tiny-rgbd, tiny-mono (online, 30 frames), tiny-batch (--solver batch),
  // office-long (300 frames, >= 10 landmarks): a missing one is an error.
  REQUIRE(cases.size() >= 4);
  for (const auto& dir : cases) {
    INFO("case " << dir);
    const auto opt = case_options(dir);
    const std::string out = temp_dir("run");
    objslam::sim::Diagnostics diag;
    objslam::sim::RunResult res;
    const bool ok = objslam::sim::run_dataset(dir + "/dataset", out, opt, nullptr, nullptr, diag, &res);
    INFO("error: " << res.error);
    REQUIRE(ok);
    REQUIRE(res.landmarks > 0);
    compare_map(dir + "/expected/map.csv", out + "/map.csv", kTolReal, kTolShape);
    compare_table(dir + "/expected/trajectory.txt", out + "/trajectory.txt", ' ', kTolReal);
  }
}

TEST_CASE("two runs produce byte-identical outputs", "[golden][determinism]") {
  // On the short monocular case (cheap under qemu; the cases are sorted by
  // name, so cases.front() would be whichever sorts first).
  const std::string dir = objslam::test::source_dir() + "/fixtures/golden/tiny-mono";
  REQUIRE(objslam::test::path_exists(dir + "/expected/map.csv"));
  const auto opt = case_options(dir);
  std::string outs[2] = {temp_dir("a"), temp_dir("b")};
  for (const auto& out : outs) {
    objslam::sim::Diagnostics diag;
    objslam::sim::RunResult res;
    REQUIRE(objslam::sim::run_dataset(dir + "/dataset", out, opt, nullptr, nullptr, diag, &res));
  }
  for (const char* f : {"map.csv", "trajectory.txt", "map.ply"}) {
    INFO(f);
    const std::string a = slurp(outs[0] + "/" + f), b = slurp(outs[1] + "/" + f);
    REQUIRE(!a.empty());
    REQUIRE(a == b);
  }
}
