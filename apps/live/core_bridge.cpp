#include "core_bridge.hpp"

#include "objslam/core/pipeline/system.hpp"
#include "objslam/io/system_rows.hpp"
#include "objslam/io/writers.hpp"

namespace objslam::live {

struct CoreBridge::Impl {
  System sys;
};
CoreBridge::CoreBridge() : impl_(std::make_unique<Impl>()) {}
CoreBridge::~CoreBridge() = default;
bool CoreBridge::init(const Intrinsics& K, bool odometry_expected, std::string* error) {
  SystemConfig cfg;
  cfg.odometry_expected = odometry_expected;
  const Status s = impl_->sys.init(cfg, K, nullptr);
  if (s != Status::kOk) {
    if (error) *error = std::string("core init failed: ") + to_string(s);
    return false;
  }
  return true;
}
bool CoreBridge::track(const CoreFrame& f) {
  SystemInput in;
  in.t_ns = f.t_ns;
  if (f.detections) {
    in.detections = f.detections->data();
    in.num_detections = f.detections->size();
  }
  in.depth = f.depth;
  in.odom_valid = f.odom.valid;
  in.odom_T_w_c = f.odom.pose;
  in.odom_cov = f.odom.covariance;
  return impl_->sys.track_and_associate(in) == Status::kOk;
}
void CoreBridge::optimise() { (void)impl_->sys.optimise(); }
void CoreBridge::finish() { (void)impl_->sys.finish(); }
Pose CoreBridge::pose() const { return impl_->sys.current_pose(); }
bool CoreBridge::pose_valid() const { return impl_->sys.pose_valid(); }
std::size_t CoreBridge::landmarks() const { return impl_->sys.num_landmarks(); }
bool CoreBridge::write_map(const std::string& path, std::string* error) const {
  return io::write_map_csv(path, io::map_rows(impl_->sys), error);
}
const char* CoreBridge::description() const { return "objslam::System"; }

}  // namespace objslam::live
