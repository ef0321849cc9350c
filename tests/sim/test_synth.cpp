// Synthetic scene generator: deterministic numerics, renderer against
// analytic geometry, detector boxes against projected extents, dataset files
// against the scene, determinism of the written bytes.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "objslam/sim/dataset.hpp"
#include "objslam/sim/synth.hpp"
#include "test_support.hpp"

namespace sy = objslam::sim::synth;
using objslam::Box;
using objslam::Mat3;
using objslam::Pose;
using objslam::Vec3;
using objslam::Vec4;

using objslam::test::slurp;

namespace {

std::string tmp_dir(const std::string& name) {
  const std::string d = (std::filesystem::temp_directory_path() / ("objslam_test_synth_" + name)).string();
  std::filesystem::remove_all(d);
  return d;
}


std::vector<std::vector<std::string>> rows(const std::string& path, char sep, bool header) {
  std::vector<std::vector<std::string>> out;
  std::ifstream f(path);
  std::string line;
  bool first = true;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header && first) {
      first = false;
      continue;
    }
    std::vector<std::string> r;
    std::stringstream ss(line);
    std::string item;
    if (sep == ' ') {
      while (ss >> item) r.push_back(item);
    } else {
      while (std::getline(ss, item, sep)) r.push_back(item);
    }
    out.push_back(r);
  }
  return out;
}

/// Camera at p looking along world direction f (z up): x right, y down.
Pose look(const Vec3& p, const Vec3& f) {
  Pose T;
  const Vec3 z = f.normalized();
  const Vec3 x = z.cross(Vec3(0, 0, 1)).normalized();
  T.R.col(0) = x;
  T.R.col(1) = z.cross(x);
  T.R.col(2) = z;
  T.t = p;
  return T;
}

/// An empty 10x10x5 m room with explicit intrinsics and no noise.
sy::Scene bare_scene(int w = 640, int h = 480) {
  sy::Scene sc;
  sc.spec.room = Vec3(10, 10, 5);
  sc.spec.width = w;
  sc.spec.height = h;
  sc.K.fx = 500;
  sc.K.fy = 500;
  sc.K.cx = w / 2.0;
  sc.K.cy = h / 2.0;
  sc.K.width = w;
  sc.K.height = h;
  sc.spec.depth_noise = 0;
  return sc;
}

sy::Object sphere(const Vec3& c, double r) {
  sy::Object o;
  o.instance = 1;
  o.label = "cup";
  o.c = c;
  o.half = Vec3(r, r, r);
  return o;
}

/// Independent ray/sphere distance (geometric form), returned as camera z.
double analytic_sphere_z(const Vec3& c_cam, double r, double x, double y) {
  const Vec3 d(x, y, 1.0);
  const double L = d.norm();
  const Vec3 dn = d / L;
  const double tca = c_cam.dot(dn);
  const double d2 = c_cam.squaredNorm() - tca * tca;
  if (d2 > r * r) return -1;
  const double dist = tca - std::sqrt(r * r - d2);
  return dist / L;
}

}  // namespace

TEST_CASE("det_sin/det_cos/det_log agree with libm", "[synth]") {
  double worst_trig = 0, worst_log = 0;
  for (int k = -2000; k <= 2000; ++k) {
    const double x = k * 0.0137;
    worst_trig = std::max(worst_trig, std::fabs(sy::det_sin(x) - std::sin(x)));
    worst_trig = std::max(worst_trig, std::fabs(sy::det_cos(x) - std::cos(x)));
  }
  for (int k = 1; k <= 4000; ++k) {
    const double x = k * 0.00073 + 1e-6 * k * k;
    worst_log = std::max(worst_log, std::fabs(sy::det_log(x) - std::log(x)) / std::max(1.0, std::fabs(std::log(x))));
  }
  REQUIRE(worst_trig < 1e-14);
  REQUIRE(worst_log < 1e-14);
  const Vec3 phi(0.3, -0.2, 0.9);
  const Mat3 R = sy::det_exp(phi);
  REQUIRE((R * R.transpose() - Mat3::Identity()).norm() < 1e-14);
  REQUIRE(std::fabs(R.determinant() - 1.0) < 1e-14);
  // quaternion round trip: R from (w,x,y,z) back to the same quaternion
  const Vec4 q = sy::quat_wxyz(R);
  REQUIRE(q(0) >= 0);
  const double ang = 2.0 * std::atan2(q.tail<3>().norm(), q(0));
  REQUIRE(std::fabs(ang - phi.norm()) < 1e-12);
  REQUIRE((q.tail<3>().normalized() - phi.normalized()).norm() < 1e-12);
}

TEST_CASE("Rng: seeded, normal variates have unit variance", "[synth]") {
  sy::Rng a(42), b(42), c(43);
  for (int k = 0; k < 100; ++k) REQUIRE(a.raw() == b.raw());
  REQUIRE(a.raw() != c.raw());
  sy::Rng r(7);
  const int n = 40000;
  double s = 0, s2 = 0;
  for (int k = 0; k < n; ++k) {
    const double z = r.normal();
    s += z;
    s2 += z * z;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  REQUIRE(std::fabs(mean) < 0.03);
  REQUIRE(std::fabs(var - 1.0) < 0.04);
  for (int k = 0; k < 1000; ++k) {
    const double u = r.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
  }
}

TEST_CASE("rendered depth equals the analytic distance (sphere, box, floor)", "[synth]") {
  sy::Scene sc = bare_scene();
  const Vec3 centre(5, 5, 1.5);
  sc.objects.push_back(sphere(centre, 0.5));
  sy::Object box;
  box.instance = 2;
  box.label = "book";
  box.shape = sy::Shape::kBox;
  box.c = Vec3(6.5, 6.0, 1.5);
  box.half = Vec3(0.3, 0.2, 0.4);
  sc.objects.push_back(box);
  const Pose T = look(Vec3(5, 2, 1.5), Vec3(0, 1, 0));  // 3 m from the sphere centre
  sy::Frame f;
  sy::render(sc, T, &f);
  REQUIRE(f.width == 640);
  // principal point: straight at the sphere centre
  const std::size_t pp = 240u * 640u + 320u;
  REQUIRE(std::fabs(f.depth[pp] - 2.5) < 1e-5);
  REQUIRE(f.instance[pp] == 0);
  const Vec3 c_cam = T.inverse() * centre;
  int checked = 0;
  for (int v = 150; v < 330; v += 7)
    for (int u = 230; u < 410; u += 7) {
      const double z = analytic_sphere_z(c_cam, 0.5, (u - sc.K.cx) / sc.K.fx, (v - sc.K.cy) / sc.K.fy);
      const std::size_t i = static_cast<std::size_t>(v) * 640u + static_cast<std::size_t>(u);
      if (z > 0) {
        REQUIRE(f.instance[i] == 0);
        REQUIRE(std::fabs(f.depth[i] - z) < 1e-5);
        REQUIRE(std::fabs(sy::object_depth(sc.objects[0], T, sc.K, u, v) - z) < 1e-9);
        ++checked;
      } else {
        REQUIRE(f.instance[i] != 0);
      }
    }
  REQUIRE(checked > 100);
  // the box's near face (y = 5.8) is a plane at z = 3.8 in the camera
  const Vec3 face_c = T.inverse() * Vec3(6.5, 5.8, 1.5);
  const int ub = static_cast<int>(std::lround(sc.K.fx * face_c(0) / face_c(2) + sc.K.cx));
  const int vb = static_cast<int>(std::lround(sc.K.fy * face_c(1) / face_c(2) + sc.K.cy));
  const std::size_t ib = static_cast<std::size_t>(vb) * 640u + static_cast<std::size_t>(ub);
  REQUIRE(f.instance[ib] == 1);
  REQUIRE(std::fabs(f.depth[ib] - 3.8) < 1e-5);
  // floor at the bottom row: ray (x, y, 1) hits z_world = 0 where the camera
  // (1.5 m high, level) has dropped 1.5 m: z = 1.5 / y
  const double yb = (479 - sc.K.cy) / sc.K.fy;
  const std::size_t ifl = 479u * 640u + 20u;
  REQUIRE(f.instance[ifl] == -1);
  REQUIRE(std::fabs(f.depth[ifl] - 1.5 / yb) < 1e-5);
  // raw depth without noise: round(z * 5000)
  sc.seed = 3;
  const std::vector<std::uint16_t> raw = sy::depth_raw(sc, f, 0);
  REQUIRE(raw[pp] == static_cast<std::uint16_t>(std::lround(f.depth[pp] * 5000.0)));
  REQUIRE(raw[pp] == 12500);
}

TEST_CASE("occlusion: the nearer object wins, the farther one's visible count drops", "[synth]") {
  sy::Scene sc = bare_scene(320, 240);
  sc.K.fx = sc.K.fy = 250;
  sc.objects.push_back(sphere(Vec3(5, 5, 1.5), 0.5));    // far
  sc.objects.push_back(sphere(Vec3(5.3, 3.8, 1.5), 0.2));  // near, in front of its right part
  sc.objects[1].instance = 2;
  const Pose T = look(Vec3(5, 2, 1.5), Vec3(0, 1, 0));
  sy::Frame f;
  sy::render(sc, T, &f, false);
  REQUIRE(f.rgb.empty());
  REQUIRE(f.visible_pixels[1] == f.silhouette_pixels[1]);
  REQUIRE(f.visible_pixels[0] < f.silhouette_pixels[0]);
  REQUIRE(f.visible_pixels[0] > 0);
  // every pixel of the near sphere has the smaller depth of the two
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    if (f.instance[i] != 1) continue;
    const int u = static_cast<int>(i % 320), v = static_cast<int>(i / 320);
    const double zfar = sy::object_depth(sc.objects[0], T, sc.K, u, v);
    if (zfar > 0) REQUIRE(f.depth[i] < zfar);
  }
}

TEST_CASE("unoccluded detection boxes equal the projected object extents", "[synth]") {
  sy::Rng rng(11);
  int tested = 0;
  double worst[2] = {0, 0};
  for (int trial = 0; trial < 40; ++trial) {
    sy::Scene sc = bare_scene(320, 240);
    sc.K.fx = sc.K.fy = 260;
    sc.K.cx = 159.5;
    sc.K.cy = 119.5;
    sy::Object o;
    o.instance = 1;
    o.label = "chair";
    o.shape = trial % 2 ? sy::Shape::kBox : sy::Shape::kEllipsoid;
    // One draw per statement, in x86-64's order: the order of the arguments'
    // evaluation differs by platform (synth_scene.cpp, draw3).
    auto draw = [&](double lo0, double hi0, double lo1, double hi1, double lo2, double hi2) {
      const double z = rng.uniform(lo2, hi2), y = rng.uniform(lo1, hi1), x = rng.uniform(lo0, hi0);
      return Vec3(x, y, z);
    };
    const Vec3 dc = draw(-0.3, 0.3, -0.3, 0.3, -0.3, 0.3);
    o.c = Vec3(5, 5, 1.2) + dc;
    o.half = draw(0.1, 0.4, 0.1, 0.4, 0.1, 0.4);
    o.R = sy::det_exp(draw(-1, 1, -1, 1, -3, 3));
    sc.objects.push_back(o);
    const double a = rng.uniform(0, 6.28);
    const Vec3 p = Vec3(5, 5, 1.4) + 2.5 * Vec3(std::cos(a), std::sin(a), 0);
    const Pose T = look(p, Vec3(5, 5, 1.2) - p);
    Box exact;
    REQUIRE(sy::projected_box(o, T, sc.K, &exact));
    if (exact(0) < 1 || exact(1) < 1 || exact(2) > 318 || exact(3) > 238) continue;  // truncated
    sy::Frame f;
    sy::render(sc, T, &f, false);
    const auto dets = sy::detect_exact(sc, f);
    REQUIRE(dets.size() == 1);
    REQUIRE(dets[0].instance == 1);
    // Visible pixel centres lie inside the exact silhouette, so the pixel box
    // (centres +- 0.5) never exceeds the exact box by more than half a pixel.
    // It may fall short where the silhouette's extreme is thinner than a
    // pixel: a tangent point of an ellipse (a fraction of a pixel) or a
    // sharp projected box corner (up to about a pixel).
    const double shortfall = o.shape == sy::Shape::kBox ? 1.5 : 0.6;
    const Box& b = dets[0].box;
    INFO("trial " << trial << " exact " << exact.transpose() << " pixels " << b.transpose());
    REQUIRE(b(0) >= exact(0) - 0.5 - 1e-9);
    REQUIRE(b(1) >= exact(1) - 0.5 - 1e-9);
    REQUIRE(b(2) <= exact(2) + 0.5 + 1e-9);
    REQUIRE(b(3) <= exact(3) + 0.5 + 1e-9);
    for (int k = 0; k < 4; ++k) REQUIRE(std::fabs(b(k) - exact(k)) <= shortfall);
    worst[o.shape == sy::Shape::kBox] = std::max(worst[o.shape == sy::Shape::kBox], (b - exact).cwiseAbs().maxCoeff());
    ++tested;
  }
  REQUIRE(tested >= 20);
  WARN("worst box edge difference: ellipsoid " << worst[0] << " px, box " << worst[1] << " px");
}

TEST_CASE("named scenes build with the documented sizes", "[synth]") {
  objslam::sim::Diagnostics diag;
  struct Want {
    const char* name;
    int lo, hi, frames, width;
  };
  const Want wants[] = {{"office", 15, 20, 300, 640},  {"fr1-like", 14, 20, 300, 640},
                        {"fr2-like", 25, 30, 600, 640}, {"fr3-like", 17, 22, 900, 640},
                        {"3rscan-like", 20, 27, 40, 640}, {"tiny", 3, 4, 30, 160}};
  for (const auto& w : wants) {
    INFO(w.name);
    sy::SceneSpec spec;
    REQUIRE(sy::named_scene(w.name, &spec));
    sy::Scene sc;
    REQUIRE(sy::build_scene(spec, 5, &sc, diag));
    REQUIRE(static_cast<int>(sc.objects.size()) >= w.lo);
    REQUIRE(static_cast<int>(sc.objects.size()) <= w.hi);
    REQUIRE(static_cast<int>(sc.gt.size()) == w.frames);
    REQUIRE(sc.K.width == w.width);
    REQUIRE(sc.odometry.size() == sc.gt.size());
    REQUIRE(sc.accel.size() == sc.gt.size());
    for (std::size_t i = 1; i < sc.stamps.size(); ++i) REQUIRE(sc.stamps[i] > sc.stamps[i - 1]);
    // camera never inside an object, objects inside the room and resting on
    // the floor or on another object's top
    for (const auto& T : sc.gt) {
      for (const auto& o : sc.objects) {
        const Vec3 pl = o.R.transpose() * (T.t - o.c);
        REQUIRE(pl.cwiseQuotient(o.half).norm() > 1.0);
      }
    }
    for (const auto& o : sc.objects) {
      REQUIRE(o.c(0) > 0);
      REQUIRE(o.c(1) > 0);
      REQUIRE(o.c(0) < sc.spec.room(0));
      REQUIRE(o.c(1) < sc.spec.room(1));
      const sy::ClassInfo* ci = sy::find_class(o.label);
      REQUIRE(ci != nullptr);
      // sizes around the prior: the sorted extents within +-25 % of the sorted prior
      std::vector<double> d = {2 * o.half(0), 2 * o.half(1), 2 * o.half(2)}, p = {ci->length, ci->width, ci->height};
      std::sort(d.begin(), d.end());
      std::sort(p.begin(), p.end());
      for (int k = 0; k < 3; ++k) {
        REQUIRE(d[static_cast<std::size_t>(k)] >= 0.75 * p[static_cast<std::size_t>(k)] * 0.999);
        REQUIRE(d[static_cast<std::size_t>(k)] <= 1.25 * p[static_cast<std::size_t>(k)] * 1.001);
      }
    }
    // the camera looks at objects: most frames see at least one
    if (w.frames <= 40 || std::string(w.name) == "tiny") {
      int seeing = 0;
      sy::Frame f;
      for (const auto& T : sc.gt) {
        sy::render(sc, T, &f, false);
        int vis = 0;
        for (int n : f.visible_pixels) vis += n > 0;
        seeing += vis > 0;
      }
      REQUIRE(seeing >= static_cast<int>(0.9 * sc.gt.size()));
    }
  }
}

TEST_CASE("write_dataset: deterministic bytes, files consistent with the scene", "[synth]") {
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene("tiny", &spec));
  spec.frames = 12;
  objslam::sim::Diagnostics diag;
  sy::Scene sc, sc2;
  REQUIRE(sy::build_scene(spec, 9, &sc, diag));
  REQUIRE(sy::build_scene(spec, 9, &sc2, diag));
  const std::string d1 = tmp_dir("a"), d2 = tmp_dir("b");
  sy::WriteOptions opt;
  opt.depth_pgm = true;
  REQUIRE(sy::write_dataset(sc, d1, opt, diag));
  REQUIRE(sy::write_dataset(sc2, d2, opt, diag));
  REQUIRE(diag.errors() == 0);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(d1))
    if (e.is_regular_file()) files.push_back(std::filesystem::relative(e.path(), d1).string());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() == 9 + 2 * 12);
  for (const auto& f : files) {
    INFO(f);
    REQUIRE(std::filesystem::exists(d2 + "/" + f));
    REQUIRE(slurp(d1 + "/" + f) == slurp(d2 + "/" + f));
  }
  // a different seed gives a different scene
  sy::Scene sc3;
  REQUIRE(sy::build_scene(spec, 10, &sc3, diag));
  REQUIRE((sc3.gt[0].t - sc.gt[0].t).norm() > 1e-6);

  // timestamps increasing in every timestamped file; listed images exist
  for (const char* name : {"groundtruth.txt", "odometry.txt", "accelerometer.txt", "rgb.txt", "depth.txt"}) {
    INFO(name);
    const auto r = rows(d1 + "/" + name, ' ', false);
    REQUIRE(r.size() == 12);
    for (std::size_t i = 1; i < r.size(); ++i) REQUIRE(std::stod(r[i][0]) > std::stod(r[i - 1][0]));
    if (std::string(name) == "rgb.txt" || std::string(name) == "depth.txt")
      for (const auto& row : r) REQUIRE(std::filesystem::exists(d1 + "/" + row[1]));
  }
  const auto dets = rows(d1 + "/detections.csv", ',', true);
  REQUIRE(!dets.empty());
  for (std::size_t i = 1; i < dets.size(); ++i) REQUIRE(std::stod(dets[i][0]) >= std::stod(dets[i - 1][0]));
  for (const auto& r : dets) {
    REQUIRE(r.size() == 8);
    const double x0 = std::stod(r[3]), y0 = std::stod(r[4]), x1 = std::stod(r[5]), y1 = std::stod(r[6]);
    REQUIRE(x0 >= 0);
    REQUIRE(y0 >= 0);
    REQUIRE(x1 > x0);
    REQUIRE(y1 > y0);
    REQUIRE(x1 <= sc.K.width - 1);
    REQUIRE(y1 <= sc.K.height - 1);
    const double score = std::stod(r[2]);
    REQUIRE(score > 0);
    REQUIRE(score <= 1);
    const int inst = std::stoi(r[7]);
    REQUIRE((inst == -1 || (inst >= 1 && inst <= static_cast<int>(sc.objects.size()))));
  }

  // objects.csv matches the scene
  const auto obj = rows(d1 + "/objects.csv", ',', true);
  REQUIRE(obj.size() == sc.objects.size());
  for (std::size_t k = 0; k < obj.size(); ++k) {
    const sy::Object& o = sc.objects[k];
    REQUIRE(std::stoi(obj[k][0]) == o.instance);
    REQUIRE(obj[k][1] == o.label);
    for (int j = 0; j < 3; ++j) {
      REQUIRE(std::fabs(std::stod(obj[k][2 + static_cast<std::size_t>(j)]) - o.c(j)) < 1e-6);
      REQUIRE(std::fabs(std::stod(obj[k][5 + static_cast<std::size_t>(j)]) - 2 * o.half(j)) < 1e-6);
    }
    const Eigen::Quaterniond q(std::stod(obj[k][8]), std::stod(obj[k][9]), std::stod(obj[k][10]), std::stod(obj[k][11]));
    REQUIRE((q.normalized().toRotationMatrix() - o.R).norm() < 1e-7);
  }
  // camera.csv
  const auto cam = rows(d1 + "/camera.csv", ',', true);
  REQUIRE(cam.size() == 1);
  REQUIRE(std::stod(cam[0][0]) == Approx(sc.K.fx).epsilon(1e-9));
  REQUIRE(std::stoi(cam[0][4]) == sc.K.width);
  REQUIRE(std::stod(cam[0][6]) == 5000.0);
  // groundtruth.txt matches the scene's poses; accelerometer ~ gravity
  const auto gt = rows(d1 + "/groundtruth.txt", ' ', false);
  const auto acc = rows(d1 + "/accelerometer.txt", ' ', false);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    for (int j = 0; j < 3; ++j) REQUIRE(std::fabs(std::stod(gt[i][1 + static_cast<std::size_t>(j)]) - sc.gt[i].t(j)) < 1e-6);
    const Eigen::Quaterniond q(std::stod(gt[i][7]), std::stod(gt[i][4]), std::stod(gt[i][5]), std::stod(gt[i][6]));
    REQUIRE((q.normalized().toRotationMatrix() - sc.gt[i].R).norm() < 1e-7);
    const Vec3 a(std::stod(acc[i][1]), std::stod(acc[i][2]), std::stod(acc[i][3]));
    const Vec3 g_c = sc.gt[i].R.transpose() * Vec3(0, 0, 9.81);
    REQUIRE((a - g_c).norm() < 6 * sc.spec.accel_noise);
  }
  // PGM depth: 16-bit big-endian, values match the renderer within noise
  const std::string pgm = slurp(d1 + "/depth/" + sy::stamp_str(sc.stamps[0]) + ".pgm");
  const std::string hdr = "P5\n160 120\n65535\n";
  REQUIRE(pgm.size() == hdr.size() + 160 * 120 * 2);
  REQUIRE(pgm.substr(0, hdr.size()) == hdr);
  sy::Frame f;
  sy::render(sc, sc.gt[0], &f, false);
  int compared = 0;
  for (std::size_t i = 0; i < f.depth.size(); i += 37) {
    const unsigned hi = static_cast<unsigned char>(pgm[hdr.size() + 2 * i]);
    const unsigned lo = static_cast<unsigned char>(pgm[hdr.size() + 2 * i + 1]);
    const double z = (hi * 256 + lo) / 5000.0;
    if (f.depth[i] < sc.spec.depth_min || f.depth[i] > sc.spec.depth_max) {
      REQUIRE(hi * 256 + lo == 0);
      continue;
    }
    REQUIRE(std::fabs(z - f.depth[i]) < 6 * sc.spec.depth_noise * f.depth[i] * f.depth[i] + 1e-4);
    ++compared;
  }
  REQUIRE(compared > 100);
  std::filesystem::remove_all(d1);
  std::filesystem::remove_all(d2);
}

TEST_CASE("scene.txt reproduces the scene; .scene files report file:line", "[synth]") {
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene("office", &spec));
  spec.frames = 20;
  objslam::sim::Diagnostics diag;
  sy::Scene sc;
  REQUIRE(sy::build_scene(spec, 4, &sc, diag));
  const std::string dir = tmp_dir("scene");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/scene.txt");
    f << sy::scene_text(sc);
  }
  sy::SceneSpec back;
  const bool parsed = sy::parse_scene_file(dir + "/scene.txt", &back, diag);
  for (const auto& d : diag.items()) INFO(d.str());
  if (!parsed) diag.print();
  REQUIRE(parsed);
  REQUIRE(diag.errors() == 0);
  sy::Scene sc2;
  REQUIRE(sy::build_scene(back, 4, &sc2, diag));
  REQUIRE(sc2.objects.size() == sc.objects.size());
  for (std::size_t k = 0; k < sc.objects.size(); ++k) {
    REQUIRE(sc2.objects[k].label == sc.objects[k].label);
    REQUIRE((sc2.objects[k].c - sc.objects[k].c).norm() == 0.0);
    REQUIRE((sc2.objects[k].half - sc.objects[k].half).norm() == 0.0);
    REQUIRE((sc2.objects[k].R - sc.objects[k].R).norm() == 0.0);
  }
  REQUIRE(sc2.gt.size() == sc.gt.size());
  for (std::size_t i = 0; i < sc.gt.size(); ++i) {
    REQUIRE((sc2.gt[i].t - sc.gt[i].t).norm() == 0.0);
    REQUIRE((sc2.gt[i].R - sc.gt[i].R).norm() == 0.0);
  }
  REQUIRE(sy::scene_text(sc2) == sy::scene_text(sc));

  {
    std::ofstream f(dir + "/bad.scene");
    f << "# a comment\nframes = 10\nfrobnicate = 3\nobject label=cup c=1,2 d=0.1,0.1,0.1\nwidth = x\n";
  }
  objslam::sim::Diagnostics bad;
  sy::SceneSpec s2;
  REQUIRE_FALSE(sy::parse_scene_file(dir + "/bad.scene", &s2, bad));
  REQUIRE(bad.errors() == 3);
  REQUIRE(bad.items()[0].line == 3);
  REQUIRE(bad.items()[1].line == 4);
  REQUIRE(bad.items()[2].line == 5);
  REQUIRE(bad.items()[0].str().find("bad.scene:3: error") != std::string::npos);
  std::filesystem::remove_all(dir);
}

// A named scene drops the random objects its camera would pass through, after
// the trajectory was planned around all of them (their centre, look-at
// targets); scene.txt must keep them (dropped=1) to give the same trajectory.
// fr2-like seed 1 drops two: without them its trajectory came out up to 8.6 cm
// away.
namespace {
/// The named scene `name` built with `seed` (REQUIREs that both succeed).
sy::Scene built_named(const char* name, std::uint64_t seed, objslam::sim::Diagnostics& diag) {
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene(name, &spec));
  sy::Scene sc;
  REQUIRE(sy::build_scene(spec, seed, &sc, diag));
  return sc;
}
}  // namespace

TEST_CASE("scene.txt reproduces a scene that dropped objects", "[synth]") {
  objslam::sim::Diagnostics diag;
  const sy::Scene sc = built_named("fr2-like", 1, diag);
  std::size_t dropped = 0;
  for (const auto& o : sc.planned) dropped += o.dropped ? 1 : 0;
  REQUIRE(dropped > 0);
  REQUIRE(sc.planned.size() == sc.objects.size() + dropped);
  const std::string text = sy::scene_text(sc);
  REQUIRE(text.find("dropped=1") != std::string::npos);
  const std::string dir = tmp_dir("scene-dropped");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/scene.txt");
    f << text;
  }
  sy::SceneSpec back;
  REQUIRE(sy::parse_scene_file(dir + "/scene.txt", &back, diag));
  REQUIRE(diag.errors() == 0);
  sy::Scene sc2;
  REQUIRE(sy::build_scene(back, 1, &sc2, diag));
  REQUIRE(sc2.objects.size() == sc.objects.size());
  for (std::size_t k = 0; k < sc.objects.size(); ++k) {
    REQUIRE(sc2.objects[k].label == sc.objects[k].label);
    REQUIRE(sc2.objects[k].instance == sc.objects[k].instance);
    REQUIRE((sc2.objects[k].c - sc.objects[k].c).norm() == 0.0);
  }
  REQUIRE(sc2.gt.size() == sc.gt.size());
  double worst = 0;
  for (std::size_t i = 0; i < sc.gt.size(); ++i) worst = std::max(worst, (sc2.gt[i].t - sc.gt[i].t).norm());
  REQUIRE(worst == 0.0);
  for (std::size_t i = 0; i < sc.odometry.size(); ++i) REQUIRE((sc2.odometry[i].t - sc.odometry[i].t).norm() == 0.0);
  REQUIRE(sy::scene_text(sc2) == text);
  std::filesystem::remove_all(dir);
}

TEST_CASE("fixture scene files parse and build", "[synth]") {
  const std::string dir = objslam::test::source_dir() + "/fixtures/scenes";
  REQUIRE(std::filesystem::exists(dir));
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".scene") continue;
    INFO(e.path().string());
    objslam::sim::Diagnostics diag;
    sy::SceneSpec spec;
    REQUIRE(sy::parse_scene_file(e.path().string(), &spec, diag));
    spec.frames = std::min(spec.frames, 10);
    sy::Scene sc;
    REQUIRE(sy::build_scene(spec, 1, &sc, diag));
    REQUIRE(!sc.objects.empty());
    ++n;
  }
  REQUIRE(n >= 1);
}

TEST_CASE("odometry: exact without noise, drifting with it", "[synth]") {
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene("office", &spec));
  spec.frames = 120;
  objslam::sim::Diagnostics diag;
  sy::Scene noisy;
  REQUIRE(sy::build_scene(spec, 2, &noisy, diag));
  spec.odo_trans_noise = spec.odo_rot_noise = spec.odo_floor_trans = spec.odo_floor_rot = spec.odo_yaw_bias = 0;
  sy::Scene exact;
  REQUIRE(sy::build_scene(spec, 2, &exact, diag));
  double worst = 0;
  for (std::size_t i = 0; i < exact.gt.size(); ++i)
    worst = std::max(worst, (exact.odometry[i].t - exact.gt[i].t).norm());
  REQUIRE(worst < 1e-9);
  REQUIRE((noisy.odometry[0].t - noisy.gt[0].t).norm() == 0.0);
  const double drift = (noisy.odometry.back().t - noisy.gt.back().t).norm();
  REQUIRE(drift > 1e-4);
  REQUIRE(drift < 0.5);
}

TEST_CASE("noisy detector: mostly true instances, some false positives, deterministic", "[synth]") {
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene("office", &spec));
  spec.frames = 60;
  spec.width = 320;
  spec.height = 240;
  spec.det_false_positive = 0.5;
  objslam::sim::Diagnostics diag;
  sy::Scene sc;
  REQUIRE(sy::build_scene(spec, 8, &sc, diag));
  sy::Rng r1(sy::stream_seed(8, 5)), r2(sy::stream_seed(8, 5));
  int total = 0, fp = 0, exact_count = 0, close = 0;
  sy::Frame f;
  for (const auto& T : sc.gt) {
    sy::render(sc, T, &f, false);
    const auto d1 = sy::detect(sc, f, &r1);
    const auto d2 = sy::detect(sc, f, &r2);
    REQUIRE(d1.size() == d2.size());
    const auto ex = sy::detect_exact(sc, f);
    exact_count += static_cast<int>(ex.size());
    for (std::size_t k = 0; k < d1.size(); ++k) {
      REQUIRE(d1[k].box == d2[k].box);
      ++total;
      if (d1[k].instance < 0) {
        ++fp;
        continue;
      }
      for (const auto& e : ex)
        if (e.instance == d1[k].instance && (e.box - d1[k].box).cwiseAbs().maxCoeff() < 10) ++close;
    }
  }
  REQUIRE(total > 0);
  REQUIRE(fp > 5);            // 0.5 per frame expected: ~30
  REQUIRE(fp < 60);
  REQUIRE(total - fp <= exact_count);  // misses only remove detections
  REQUIRE(close > 0.8 * (total - fp));
}

TEST_CASE("TUM trajectory replay keeps the relative motion", "[synth]") {
  OBJSLAM_REQUIRE_SHARED();
  const std::string path = objslam::test::shared_dir() + "/data/tum_fr3_cabinet/groundtruth.txt";
  sy::SceneSpec spec;
  REQUIRE(sy::named_scene("office", &spec));
  std::string err;
  REQUIRE(sy::apply_setting(&spec, "trajectory", "tum:" + path, &err));
  spec.fps = 2.0;
  spec.frames = 20;
  objslam::sim::Diagnostics diag;
  sy::Scene sc;
  REQUIRE(sy::build_scene(spec, 1, &sc, diag));
  REQUIRE(sc.gt.size() >= 10);
  REQUIRE(!sc.objects.empty());
  // first TUM pose (read independently)
  const auto r = rows(path, ' ', false);
  const double t0 = std::stod(r[0][0]);
  REQUIRE(std::fabs(sc.stamps[0] - t0) < 1e-9);
  const Eigen::Quaterniond q0(std::stod(r[0][7]), std::stod(r[0][4]), std::stod(r[0][5]), std::stod(r[0][6]));
  REQUIRE((q0.normalized().toRotationMatrix() - sc.gt[0].R).norm() < 1e-9);
  // the trajectory is only translated: every frame = the file's pose
  // (linearly interpolated at the frame's stamp) + one constant shift
  const Vec3 p0(std::stod(r[0][1]), std::stod(r[0][2]), std::stod(r[0][3]));
  const Vec3 shift = sc.gt[0].t - p0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < sc.gt.size(); ++i) {
    while (k + 2 < r.size() && std::stod(r[k + 1][0]) < sc.stamps[i]) ++k;
    const double ta = std::stod(r[k][0]), tb = std::stod(r[k + 1][0]);
    const Vec3 pa(std::stod(r[k][1]), std::stod(r[k][2]), std::stod(r[k][3]));
    const Vec3 pb(std::stod(r[k + 1][1]), std::stod(r[k + 1][2]), std::stod(r[k + 1][3]));
    const Vec3 p = pa + (pb - pa) * ((sc.stamps[i] - ta) / (tb - ta));
    REQUIRE((sc.gt[i].t - p - shift).norm() < 1e-9);
  }
  for (const auto& T : sc.gt) {
    REQUIRE(T.t(0) > 0);
    REQUIRE(T.t(1) > 0);
    REQUIRE(T.t(0) < sc.spec.room(0));
    REQUIRE(T.t(1) < sc.spec.room(1));
  }
}

TEST_CASE("the dataset loader reads a synthetic dataset without any warning", "[synth]") {
  objslam::sim::Diagnostics diag;
  const sy::Scene sc = built_named("tiny", 21, diag);
  const std::string dir = tmp_dir("load");
  sy::WriteOptions opt;
  REQUIRE(sy::write_dataset(sc, dir, opt, diag));
  objslam::sim::LoadOptions lo;
  lo.strict = true;
  objslam::sim::Diagnostics ld;
  const objslam::sim::Dataset ds = objslam::sim::load_dataset(dir, lo, ld);
  for (const auto& d : ld.items()) INFO(d.str());
  if (!ld.items().empty()) ld.print();
  REQUIRE(ld.items().empty());
  REQUIRE(ds.ok);
  REQUIRE(ds.frames.size() == sc.gt.size());
  REQUIRE(!ds.monocular);
  REQUIRE(ds.camera.K.width == sc.K.width);
  REQUIRE(ds.camera.depth_scale == sc.spec.depth_scale);
  REQUIRE(ds.objects.size() == sc.objects.size());
  REQUIRE(ds.accelerometer.size() == sc.gt.size());
  const auto det_rows = rows(dir + "/detections.csv", ',', true);
  REQUIRE(ds.detections_read == det_rows.size());
  REQUIRE(ds.detections_unmatched == 0);
  for (std::size_t i = 0; i < ds.frames.size(); ++i) {
    REQUIRE(ds.frames[i].has_groundtruth);
    REQUIRE(ds.frames[i].has_odometry);
    REQUIRE((ds.frames[i].groundtruth.t - sc.gt[i].t).norm() < 1e-5);
  }
  std::filesystem::remove_all(dir);
}
