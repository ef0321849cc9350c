// Writers: atomic replacement under faults, map.csv / trajectory / timing /
// PLY / summary.json content, deterministic label colours, PGM round trip.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <sstream>

#include "io_test_util.hpp"
#include "objslam/io/atomic_file.hpp"
#include "objslam/io/csv.hpp"
#include "objslam/io/map_csv.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/sim/pgm.hpp"

using namespace objslam;
using namespace objslam::io;
using namespace objslam::sim;
using objslam::test_io::has_diag;
using objslam::test_io::TempDir;

namespace {
std::size_t files_in(const std::string& dir) { return list_files(dir, "").size(); }
}  // namespace

TEST_CASE("atomic write replaces the file and leaves no temporary") {
  TempDir t;
  Diagnostics wd;
  REQUIRE(write_file_atomic(t.file("a.txt"), "first\n", wd));
  REQUIRE(t.read("a.txt") == "first\n");
  REQUIRE(write_file_atomic(t.file("a.txt"), "second\n", wd));
  REQUIRE(t.read("a.txt") == "second\n");
  REQUIRE(files_in(t.path) == 1);
}

TEST_CASE("atomic write: a failed write leaves the old file intact") {
  TempDir t;
  Diagnostics wd;
  REQUIRE(write_file_atomic(t.file("map.csv"), "old content\n", wd));
  const std::string big(100000, 'x');
  for (auto fault : {AtomicWriteFault::kPartialWrite, AtomicWriteFault::kBeforeRename}) {
    set_atomic_write_fault_for_testing(fault);
    wd.clear();
    REQUIRE_FALSE(write_file_atomic(t.file("map.csv"), big, wd));
    REQUIRE(wd.errors() == 1);
    REQUIRE(wd.items()[0].file == t.file("map.csv"));
    REQUIRE(wd.items()[0].line == 0);
    REQUIRE(wd.items()[0].str().find(t.file("map.csv") + ": error: ") == 0);
    REQUIRE(wd.items()[0].message.find("injected fault") != std::string::npos);
    REQUIRE(t.read("map.csv") == "old content\n");
    REQUIRE(files_in(t.path) == 1);  // the temporary file was removed
  }
  // the fault is one-shot
  REQUIRE(write_file_atomic(t.file("map.csv"), "new\n", wd));
  REQUIRE(t.read("map.csv") == "new\n");
}

TEST_CASE("atomic write: real failures (rename over a folder, missing folder)") {
  TempDir t;
  t.mkdir("out.csv");  // a folder where the file should go: rename fails
  Diagnostics wd;
  REQUIRE_FALSE(write_file_atomic(t.file("out.csv"), "x", wd));
  REQUIRE(has_diag(wd, t.file("out.csv") + ": error: rename failed"));
  REQUIRE(is_directory(t.file("out.csv")));
  REQUIRE(files_in(t.path) == 0);  // no temporary left behind
  REQUIRE_FALSE(write_file_atomic(t.file("no/such/dir.csv"), "x", wd));
  REQUIRE(has_diag(wd, t.file("no/such/dir.csv") + ": error: cannot create temporary file"));
}

TEST_CASE("map.csv: header, canonical quaternion, optional instance column") {
  MapRow r;
  r.id = 3;
  r.label = "dining table";
  r.c = Vec3(1, -2, 0.5);
  r.a = Vec3(0.4, 0.3, 0.2);
  r.q = Eigen::Quaterniond(-0.5, 0.5, -0.5, 0.5);  // qw < 0 flips to qw > 0
  r.observations = 12;
  std::string s = map_csv_text({r});
  const auto lines = split_lines(s);
  REQUIRE(lines.size() == 2);
  REQUIRE(lines[0].text == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations");
  auto f = split_csv(lines[1].text);
  REQUIRE(f.size() == 13);
  REQUIRE(f[1] == "dining table");
  double v = 0;
  REQUIRE(parse_double(f[8], v));
  REQUIRE(v == 0.5);
  REQUIRE(parse_double(f[9], v));
  REQUIRE(v == -0.5);
  REQUIRE(f[12] == "12");
  r.instance = 4;
  s = map_csv_text({r});
  REQUIRE(split_lines(s)[0].text == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations,instance");
  REQUIRE(split_csv(split_lines(s)[1].text).back() == "4");
}

namespace {
/// The rows written with write_map_csv and read back with read_map_csv (no
/// error on either side).
std::vector<EstObject> map_round_trip(const TempDir& dir, const std::vector<MapRow>& rows) {
  const std::string p = dir.path + "/map.csv";
  Diagnostics wdiag;
  REQUIRE(write_map_csv(p, rows, wdiag));
  Diagnostics diag;
  std::vector<EstObject> est;
  REQUIRE(read_map_csv(p, est, diag));
  REQUIRE(diag.errors() == 0);
  REQUIRE(est.size() == rows.size());
  return est;
}
/// A map.csv of the one row `text` under `header`: refused with one error on
/// line 2 that quotes `what`.
void require_bad_row(TempDir& dir, const std::string& header, const std::string& text, const std::string& what) {
  dir.write("map.csv", header + "\n" + text + "\n");
  Diagnostics d2;
  std::vector<EstObject> e2;
  REQUIRE(read_map_csv(dir.path + "/map.csv", e2, d2));
  REQUIRE(e2.empty());
  REQUIRE(d2.errors() == 1);
  REQUIRE(d2.items().at(0).line == 2);
  REQUIRE(d2.items().at(0).message.find(what) != std::string::npos);
}
}  // namespace

TEST_CASE("map.csv: a shape column when a landmark is a box, read back; a bad shape names its line") {
  MapRow e, b;
  e.id = 1;
  e.label = "cup";
  b.id = 2;
  b.label = "dining table";
  b.a = Vec3(0.8, 0.45, 0.375);
  REQUIRE(split_lines(map_csv_text({e}))[0].text == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations");
  b.box = true;
  const std::string s = map_csv_text({e, b});
  const auto lines = split_lines(s);
  REQUIRE(lines[0].text == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations,shape");
  REQUIRE(split_csv(lines[1].text).back() == "ellipsoid");
  REQUIRE(split_csv(lines[2].text).back() == "box");
  TempDir dir;
  const std::vector<EstObject> est = map_round_trip(dir, {e, b});
  REQUIRE_FALSE(est[0].box);
  REQUIRE(est[1].box);
  REQUIRE(est[1].a.isApprox(Vec3(0.8, 0.45, 0.375), 1e-6));
  require_bad_row(dir, "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations,shape", "1,cup,0,0,0,1,1,1,1,0,0,0,3,cube",
                  "'cube'");
}

TEST_CASE("map.csv: a constrained column when a landmark is not determined by its views, read back") {
  MapRow a, b;
  a.id = 1;
  a.label = "cup";
  a.constrained = 1;
  b.id = 2;
  b.label = "book";
  b.constrained = 1;
  // All determined (or not known): the file reads as before.
  REQUIRE(split_lines(map_csv_text({a, b}))[0].text == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations");
  b.constrained = 0;
  b.box = true;
  b.instance = 7;
  const std::string s = map_csv_text({a, b});
  const auto lines = split_lines(s);
  REQUIRE(lines[0].text == "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations,shape,constrained,instance");
  REQUIRE(split_csv(lines[1].text)[14] == "1");
  REQUIRE(split_csv(lines[2].text)[14] == "0");
  TempDir dir;
  const std::vector<EstObject> est = map_round_trip(dir, {a, b});
  REQUIRE(est[0].constrained == 1);
  REQUIRE(est[1].constrained == 0);
  REQUIRE(est[1].box);
  REQUIRE(est[1].instance == 7);
  require_bad_row(dir, "id,label,cx,cy,cz,ax,ay,az,qw,qx,qy,qz,observations,constrained",
                  "1,cup,0,0,0,1,1,1,1,0,0,0,3,yes", "'constrained'");
  // Without the column: not known.
  a.constrained = -1;
  REQUIRE(map_round_trip(dir, {a})[0].constrained == -1);
}

TEST_CASE("map.ply: a box-shaped landmark's vertices lie on its box") {
  MapRow b;
  b.label = "dining table";
  b.c = Vec3(1, 2, 0.4);
  b.a = Vec3(0.8, 0.45, 0.375);
  b.box = true;
  const auto lines = split_lines(map_ply_text({b}, 4, 8));
  std::size_t i = 0;
  while (i < lines.size() && lines[i].text != "end_header") ++i;
  int n = 0;
  for (++i; i < lines.size(); ++i) {
    std::istringstream in(lines[i].text);
    double x = 0, y = 0, z = 0;
    int r = 0, g = 0, bl = 0;
    if (!(in >> x >> y >> z >> r >> g >> bl)) break;  // the faces follow
    const Vec3 u = (Vec3(x, y, z) - b.c).cwiseQuotient(b.a);
    REQUIRE(std::fabs(u.cwiseAbs().maxCoeff() - 1.0) < 1e-5);
    ++n;
  }
  REQUIRE(n == 2 + 3 * 8);
}

TEST_CASE("trajectory.txt is TUM and reads back") {
  std::vector<TrajectoryRow> rows(2);
  rows[0].t_ns = 1341841278842700000LL;
  rows[0].T_w_c.t = Vec3(1.25, -0.5, 2);
  rows[1].t_ns = 1341841279510700000LL;
  rows[1].T_w_c.R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  TempDir t;
  Diagnostics wd;
  REQUIRE(write_trajectory(t.file("trajectory.txt"), rows, wd));
  const std::string text = t.read("trajectory.txt");
  REQUIRE(split_lines(text)[1].text == "1341841278.842700 1.250000 -0.500000 2.000000 0.000000 0.000000 0.000000 1.000000");
  Diagnostics d;
  std::vector<TimedPose> back;
  REQUIRE(parse_tum_trajectory(text, "trajectory.txt", back, d));
  REQUIRE(d.items().empty());
  REQUIRE(back.size() == 2);
  REQUIRE(back[1].t_ns == rows[1].t_ns);
  REQUIRE((back[1].pose.R - rows[1].T_w_c.R).norm() < 1e-5);  // 6 printed decimals
}

TEST_CASE("timing.csv adds a total column") {
  const std::string s = timing_csv_text({"detect", "solve"}, {{1000000000LL, {1.5, 2.25}}});
  const auto l = split_lines(s);
  REQUIRE(l[0].text == "timestamp,detect,solve,total");
  REQUIRE(l[1].text == "1.000000,1.500,2.250,3.750");
}

TEST_CASE("map.ply: counts, vertices on the ellipsoid, colours by label") {
  MapRow a, b;
  a.label = "chair";
  a.c = Vec3(1, 2, 3);
  a.a = Vec3(0.5, 0.25, 1);
  a.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3::UnitZ()));
  b.label = "tv";
  const int rings = 4, segs = 6;
  const std::string s = map_ply_text({a, b}, rings, segs);
  const auto lines = split_lines(s);
  const int nv = 2 + (rings - 1) * segs, nf = 2 * segs * (rings - 1);
  REQUIRE(s.find("element vertex " + std::to_string(2 * nv) + "\n") != std::string::npos);
  REQUIRE(s.find("element face " + std::to_string(2 * nf) + "\n") != std::string::npos);
  std::size_t h = 0;
  while (lines[h].text != "end_header") ++h;
  REQUIRE(lines.size() == h + 1 + 2 * nv + 2 * nf);
  const Mat3 R = a.q.toRotationMatrix();
  const auto ca = label_colour("chair");
  for (int k = 0; k < nv; ++k) {
    const auto f = split_ws(lines[h + 1 + k].text);
    REQUIRE(f.size() == 6);
    double x, y, z;
    REQUIRE(parse_double(f[0], x));
    REQUIRE(parse_double(f[1], y));
    REQUIRE(parse_double(f[2], z));
    const Vec3 u = (R.transpose() * (Vec3(x, y, z) - a.c)).cwiseQuotient(a.a);
    REQUIRE(std::abs(u.norm() - 1.0) < 1e-5);
    REQUIRE(f[3] == std::to_string(ca[0]));
    REQUIRE(f[5] == std::to_string(ca[2]));
  }
  // every face index is inside the vertex list
  for (std::size_t k = h + 1 + 2 * nv; k < lines.size(); ++k) {
    const auto f = split_ws(lines[k].text);
    REQUIRE(f.size() == 4);
    for (int j = 1; j < 4; ++j) {
      int idx = -1;
      REQUIRE(parse_int(f[static_cast<std::size_t>(j)], idx));
      REQUIRE(idx >= 0);
      REQUIRE(idx < 2 * nv);
    }
  }
}

TEST_CASE("label colours are deterministic and distinguish classes") {
  REQUIRE(label_colour("chair") == label_colour("chair"));
  REQUIRE(label_colour("chair") != label_colour("cup"));
  REQUIRE(label_colour("tv") != label_colour("laptop"));
}

TEST_CASE("summary.json: ordered keys, escaping, nested objects, non-finite -> null") {
  JsonObject inner;
  inner.add("ate_rmse_m", 0.125).add("frames", 58);
  JsonObject top;
  top.add("dataset", std::string("tum \"fr3\"\n")).add("ok", true).add("metrics", inner).add("bad", std::numeric_limits<double>::quiet_NaN());
  top.add("labels", std::vector<std::string>{"chair", "tv"});
  const std::string s = top.str();
  REQUIRE(s ==
          "{\n  \"dataset\": \"tum \\\"fr3\\\"\\n\",\n  \"ok\": true,\n  \"metrics\": {\n    \"ate_rmse_m\": 0.125,\n"
          "    \"frames\": 58\n  },\n  \"bad\": null,\n  \"labels\": [\"chair\", \"tv\"]\n}\n");
}

TEST_CASE("16-bit PGM round trip and malformed headers") {
  const int w = 7, h = 5;
  std::vector<std::uint16_t> px(w * h);
  for (int i = 0; i < w * h; ++i) px[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(i * 1871 + 3);
  px[0] = 65535;
  px[1] = 0;
  TempDir t;
  std::string err;
  Diagnostics wd;
  REQUIRE(write_pgm16(t.file("d.pgm"), w, h, px.data(), wd));
  PnmImage im;
  REQUIRE(read_pnm(t.file("d.pgm"), im, err));
  REQUIRE(im.width == w);
  REQUIRE(im.height == h);
  REQUIRE(im.channels == 1);
  REQUIRE(im.sixteen_bit());
  REQUIRE(im.samples == px);
  // big-endian on disk
  const std::string raw = t.read("d.pgm");
  REQUIRE(static_cast<unsigned char>(raw[raw.size() - 2 * w * h + 2 * 2]) == (px[2] >> 8));

  std::vector<std::uint8_t> rgb(3 * 2 * 2);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 20);
  REQUIRE(write_pnm8(t.file("c.ppm"), 2, 2, 3, rgb.data(), wd));
  REQUIRE(read_pnm(t.file("c.ppm"), im, err));
  REQUIRE(im.channels == 3);
  REQUIRE(im.bytes() == rgb);

  auto bad = [&](const std::string& data, const std::string& expect) {
    PnmImage x;
    std::string e;
    const bool ok = decode_pnm(reinterpret_cast<const std::uint8_t*>(data.data()), data.size(), x, e);
    INFO(data.substr(0, 20) << " -> " << e);
    REQUIRE_FALSE(ok);
    REQUIRE(e.find(expect) != std::string::npos);
  };
  bad("P2\n1 1\n255\n0", "magic");
  bad("P5\n1\n", "malformed header");
  bad("P5\n0 1\n255\n", "invalid image size");
  bad("P5\n1 1\n70000\n\x01\x02", "maxval");
  bad("P5\n2 2\n65535\n\x01\x02", "truncated raster");
  // comments in the header are allowed
  const std::string ok = "P5\n# made by hand\n2 1\n255\n\x07\x09";
  REQUIRE(decode_pnm(reinterpret_cast<const std::uint8_t*>(ok.data()), ok.size(), im, err));
  REQUIRE(im.samples == std::vector<std::uint16_t>{7, 9});
}

TEST_CASE("thin_if_full keeps every second trajectory row once the bound is reached") {
  std::vector<TrajectoryRow> rows;
  for (int i = 0; i < 5; ++i) rows.push_back({i, Pose{}});
  REQUIRE_FALSE(thin_if_full(&rows, 6));
  REQUIRE(rows.size() == 5);
  rows.push_back({5, Pose{}});
  REQUIRE(thin_if_full(&rows, 6));
  REQUIRE(rows.size() == 3);
  REQUIRE(rows[0].t_ns == 0);
  REQUIRE(rows[1].t_ns == 2);
  REQUIRE(rows[2].t_ns == 4);
}
