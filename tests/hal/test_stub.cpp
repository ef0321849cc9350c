// The stub backend reports "no device" and leaves outputs untouched.
#include <catch2/catch.hpp>

#include <cerrno>
#include <cstring>

#include "objslam/hal/stub.hpp"

using namespace objslam::hal;

TEST_CASE("stub backends report no device") {
  StubCamera cam;
  REQUIRE(cam.start() == -ENODEV);
  RgbdFrame f;
  f.sequence = 77;
  REQUIRE_FALSE(cam.read(f));
  REQUIRE(f.sequence == 77);
  REQUIRE(cam.stats().delivered == 0);
  REQUIRE(std::strstr(cam.name(), "no device") != nullptr);

  StubOdometry odo;
  OdometryMeasurement m;
  m.t_ns = 5;
  REQUIRE_FALSE(odo.update(f, m));
  REQUIRE(m.t_ns == 5);
  REQUIRE_FALSE(m.valid);

  StubDetector det;
  DetectionList dl;
  REQUIRE_FALSE(det.detect(f, dl));
  REQUIRE(dl.empty());

  StubImu imu;
  ImuSample s;
  s.t_ns = 9;
  REQUIRE_FALSE(imu.read(100, s));
  REQUIRE(s.t_ns == 9);
}
