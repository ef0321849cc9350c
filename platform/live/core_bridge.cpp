#include "core_bridge.hpp"

#include <Eigen/Geometry>
#include <cerrno>
#include <cstdio>
#include <cstring>

#if defined(OBJSLAM_HAVE_SYSTEM)
#include "objslam/core/pipeline/system.hpp"
#endif

namespace objslam::live {
namespace {

struct MapRow {
  unsigned id = 0;
  std::string label;
  bool confirmed = false;
  unsigned observations = 0;
  Quadric q;
};

bool write_rows(const std::string& path, const MapRow* rows, std::size_t n, std::string* error) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) {
    if (error) *error = tmp + ": cannot write: " + std::strerror(errno);
    return false;
  }
  std::fprintf(f, "id,label,confirmed,observations,tx,ty,tz,qx,qy,qz,qw,sx,sy,sz\n");
  for (std::size_t i = 0; i < n; ++i) {
    const MapRow& r = rows[i];
    Eigen::Quaterniond q(r.q.R);
    q.normalize();
    std::fprintf(f, "%u,%s,%d,%u,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", r.id, r.label.c_str(),
                 r.confirmed ? 1 : 0, r.observations, r.q.t.x(), r.q.t.y(), r.q.t.z(), q.x(), q.y(), q.z(), q.w(),
                 r.q.s.x(), r.q.s.y(), r.q.s.z());
  }
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = path + ": write/rename failed";
    return false;
  }
  return true;
}

}  // namespace

#if defined(OBJSLAM_HAVE_SYSTEM)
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
std::size_t CoreBridge::landmarks() const { return impl_->sys.num_landmarks(); }
bool CoreBridge::write_map(const std::string& path, std::string* error) const {
  const std::size_t n = impl_->sys.num_landmarks();
  std::unique_ptr<MapRow[]> rows(new MapRow[n > 0 ? n : 1]);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    LandmarkInfo li;
    if (!impl_->sys.landmark(i, &li)) continue;
    rows[k].id = li.id;
    rows[k].label = li.label.c_str();
    rows[k].confirmed = li.confirmed;
    rows[k].observations = li.observations;
    rows[k].q = li.q;
    ++k;
  }
  return write_rows(path, rows.get(), k, error);
}
const char* CoreBridge::description() const { return "objslam::System"; }
#else
struct CoreBridge::Impl {
  Pose pose;
};
CoreBridge::CoreBridge() : impl_(std::make_unique<Impl>()) {}
CoreBridge::~CoreBridge() = default;
bool CoreBridge::init(const Intrinsics&, bool, std::string*) { return true; }
bool CoreBridge::track(const CoreFrame& f) {
  if (f.odom.valid) impl_->pose = f.odom.pose;
  return true;
}
void CoreBridge::optimise() {}
void CoreBridge::finish() {}
Pose CoreBridge::pose() const { return impl_->pose; }
std::size_t CoreBridge::landmarks() const { return 0; }
bool CoreBridge::write_map(const std::string& path, std::string* error) const {
  return write_rows(path, nullptr, 0, error);
}
const char* CoreBridge::description() const { return "odometry pass-through (core pipeline not built)"; }
#endif

}  // namespace objslam::live
