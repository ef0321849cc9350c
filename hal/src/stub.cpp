#include "objslam/hal/stub.hpp"

#include <cerrno>

namespace objslam::hal {

int StubCamera::start() { return -ENODEV; }
bool StubCamera::read(RgbdFrame&) { return false; }
bool StubOdometry::update(const RgbdFrame&, OdometryMeasurement&) { return false; }
bool StubDetector::detect(const RgbdFrame&, DetectionList&) { return false; }
bool StubImu::read(std::int64_t, ImuSample&) { return false; }

}  // namespace objslam::hal
