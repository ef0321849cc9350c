#include "core_bridge.hpp"

#include <cstdio>
#include <cstring>

#include "objslam/apps/checkpoint.hpp"
#include "objslam/core/pipeline/system.hpp"
#include "objslam/io/system_rows.hpp"
#include "objslam/io/writers.hpp"

namespace objslam::live {

struct CoreBridge::Impl {
  System sys;
};
CoreBridge::CoreBridge() : impl_(std::make_unique<Impl>()) {}
CoreBridge::~CoreBridge() = default;
Status CoreBridge::init(const Intrinsics& K, bool odometry_expected) {
  SystemConfig cfg;
  cfg.odometry_expected = odometry_expected;
  return impl_->sys.init(cfg, K, nullptr);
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
void CoreBridge::optimize() { (void)impl_->sys.optimize(); }
void CoreBridge::finish() { (void)impl_->sys.finish(); }
Pose CoreBridge::pose() const { return impl_->sys.current_pose(); }
bool CoreBridge::pose_valid() const { return impl_->sys.pose_valid(); }
std::size_t CoreBridge::landmarks() const { return impl_->sys.num_landmarks(); }
bool CoreBridge::write_map(const std::string& path, io::Diagnostics& diag) const {
  return io::write_map_csv(path, io::map_rows(impl_->sys), diag);
}
const char* CoreBridge::description() const { return "objslam::System"; }
bool CoreBridge::last_was_keyframe() const { return impl_->sys.last_was_keyframe(); }

std::uint64_t CoreBridge::fingerprint() const { return checkpoint::fingerprint(impl_->sys); }

std::string CoreBridge::counters_text() const {
  const SystemCounters& c = impl_->sys.counters();
  char b[256];
  std::snprintf(b, sizeof b,
                "core_keyframes %llu\ncore_frames_before_odometry %llu\ncore_odometry_gaps %llu\n"
                "core_frames_held %llu\ncore_gaps_bridged %llu\n",
                static_cast<unsigned long long>(c.keyframes), static_cast<unsigned long long>(c.frames_before_odometry),
                static_cast<unsigned long long>(c.odometry_gaps), static_cast<unsigned long long>(c.frames_held),
                static_cast<unsigned long long>(c.gaps_bridged));
  return b;
}

}  // namespace objslam::live
