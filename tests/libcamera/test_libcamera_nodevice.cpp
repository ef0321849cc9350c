// The libcamera backend on a machine without a camera: start() must report
// "no camera" with -ENODEV and every read must fail cleanly. On a machine
// WITH a camera this suite checks that frames arrive instead.
#include <catch2/catch.hpp>

#include <cerrno>
#include <string>

#include "objslam/platform/libcamera_camera.hpp"

using objslam::platform::LibcameraCamera;
using objslam::platform::LibcameraOptions;

TEST_CASE("libcamera backend: clean result with or without a camera") {
  LibcameraOptions o;
  o.read_timeout_ms = 50;
  LibcameraCamera cam(o);
  const int ret = cam.start();
  objslam::hal::RgbdFrame f;
  f.sequence = 4242;
  if (ret == -ENODEV) {
    REQUIRE(cam.last_error().find("no camera") != std::string::npos);
    REQUIRE_FALSE(cam.read(f));
    REQUIRE(f.sequence == 4242);
    REQUIRE(cam.stats().delivered == 0);
    cam.stop();
    cam.stop();  // idempotent
    REQUIRE(cam.start() == -ENODEV);  // and retryable
  } else {
    WARN("a camera is present: " << cam.name());
    REQUIRE(ret == 0);
    bool got = false;
    for (int i = 0; i < 40 && !got; ++i) got = cam.read(f);
    REQUIRE(got);
    REQUIRE(f.colour.valid());
    cam.stop();
  }
}

TEST_CASE("libcamera backend: unknown camera id reports no device") {
  LibcameraOptions o;
  o.camera_id = "/no/such/camera";
  LibcameraCamera cam(o);
  REQUIRE(cam.start() == -ENODEV);
  REQUIRE(cam.last_error().find("no camera") != std::string::npos);
}
