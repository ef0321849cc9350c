// libFuzzer target: TUM lists/trajectories/associate.txt/accelerometer, 3RScan _info.txt
// and pose files. Accepted timestamps must be strictly increasing and poses
// finite with orthonormal rotations.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "objslam/io/tum.hpp"
#include "objslam/sim/dataset.hpp"
#include "objslam/sim/io_names.hpp"

using namespace objslam;
using namespace objslam::sim;

template <typename T>
static void check_increasing(const std::vector<T>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i].t_ns > v[i - 1].t_ns)) std::abort();
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Diagnostics d;
  std::vector<TimedPath> list;
  parse_tum_list(text, "rgb.txt", list, d);
  check_increasing(list);
  std::vector<TimedPose> traj;
  parse_tum_trajectory(text, "gt.txt", traj, d);
  check_increasing(traj);
  for (const auto& p : traj) {
    if (!p.pose.allFinite() || (p.pose.R.transpose() * p.pose.R - Mat3::Identity()).norm() > 1e-9) std::abort();
  }
  std::vector<TimedAssociation> assoc;
  parse_tum_associations(text, "associate.txt", assoc, d);
  for (std::size_t i = 1; i < assoc.size(); ++i)
    if (!(assoc[i].t_rgb_ns > assoc[i - 1].t_rgb_ns)) std::abort();
  std::vector<TimedVec3> acc;
  parse_tum_vec3(text, "acc.txt", acc, d);
  check_increasing(acc);
  CameraModel c;
  if (parse_rscan_info(text, "_info.txt", c, d) && !c.valid()) std::abort();
  Pose p;
  if (parse_rscan_pose(text, "pose.txt", p, d) && !p.allFinite()) std::abort();
  // association of the parsed streams: one-to-one, within the bound
  std::vector<std::int64_t> a, b;
  for (const auto& x : list) a.push_back(x.t_ns);
  for (const auto& x : traj) b.push_back(x.t_ns);
  for (const auto& x : acc) b.push_back(x.t_ns / 3);
  std::vector<char> ua(a.size()), ub(b.size());
  for (const auto& m : associate(a, b, 20000000)) {
    if (ua[m.first] || ub[m.second]) std::abort();
    ua[m.first] = ub[m.second] = 1;
    const std::int64_t diff = a[m.first] - b[m.second];
    if (diff >= 20000000 || diff <= -20000000) std::abort();
  }
  return 0;
}
