#include "core_bridge.hpp"

#include <cstdio>
#include <cstring>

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

namespace {
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class M>
  void doubles(const M& m) {  // element by element: the bits, not a padded struct
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const double v = m.data()[i];
      bytes(&v, sizeof v);
    }
  }
};
}  // namespace

std::uint64_t CoreBridge::fingerprint() const {
  const System& sys = impl_->sys;
  Fnv f;
  for (std::size_t i = 0; i < sys.num_landmarks(); ++i) {
    LandmarkInfo l;
    if (!sys.landmark(i, &l)) continue;
    f.bytes(&l.id, sizeof l.id);
    f.bytes(l.label.c_str(), std::strlen(l.label.c_str()));
    f.bytes(&l.observations, sizeof l.observations);
    const unsigned char confirmed = l.confirmed ? 1 : 0;
    f.bytes(&confirmed, 1);
    f.doubles(l.q.R);
    f.doubles(l.q.t);
    f.doubles(l.q.s);
  }
  const Pose p = sys.current_pose();
  f.doubles(p.R);
  f.doubles(p.t);
  const std::uint64_t n[2] = {sys.counters().frames, sys.counters().keyframes};
  f.bytes(n, sizeof n);
  return f.h;
}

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
