// The ground truth of a bag from its /tf samples (rosbag.hpp). No ROS type
// here: the bag reader hands over the transforms as TfSample.
#include <algorithm>
#include <map>
#include <set>

#include "objslam/io/csv.hpp"
#include "objslam/sim/rosbag.hpp"

namespace objslam::sim {
namespace {

/// One link of the chain: T_parent_child over time, in stamp order.
struct Link {
  std::string parent, child;
  std::vector<std::int64_t> t;
  std::vector<Pose> T;
};

std::string where(const TfSample& s) {
  return "/tf message " + std::to_string(s.message) + " (t=" + format_timestamp(s.t_ns) + ")";
}

}  // namespace

bool compose_tf_chain(const std::vector<TfSample>& samples, const std::string& world, const std::string& target,
                      const std::string& file, std::vector<TimedPose>& out, Diagnostics& diag) {
  // child -> its samples in bag order. A std::map, so that the walk and any
  // message about it never depend on hashing or pointer order.
  std::map<std::string, std::vector<const TfSample*>> by_child;
  for (const auto& s : samples) by_child[s.child].push_back(&s);
  if (target == world) {
    diag.error(file, 0, "the images' frame_id is the world frame '" + world + "': no camera pose in /tf");
    return false;
  }

  // Walk from the image frame up to the world; the chain's links root first.
  std::vector<Link> chain;
  std::set<std::string> visited;
  for (std::string cur = target; cur != world;) {
    if (!visited.insert(cur).second) {
      diag.error(file, 0, "/tf has a cycle through frame '" + cur + "'; no pose of '" + target + "' in '" + world + "'");
      return false;
    }
    auto it = by_child.find(cur);
    if (it == by_child.end()) {
      diag.error(file, 0,
                 "no /tf transform to frame '" + cur + "': the chain from '" + world + "' to '" + target +
                     "' does not reach the world" + (samples.empty() ? " (no /tf messages)" : ""));
      return false;
    }
    Link link;
    link.child = cur;
    link.parent = it->second.front()->parent;
    bool other_parent_reported = false;
    for (const TfSample* s : it->second) {
      if (s->parent != link.parent) {
        // tf allows one parent per frame; a later re-parenting is not followed.
        if (!other_parent_reported)
          diag.warning(file, 0,
                       where(*s) + ": '" + cur + "' has parent '" + s->parent + "', earlier '" + link.parent +
                           "'; transforms with the later parent ignored");
        other_parent_reported = true;
        continue;
      }
      Pose T;
      if (!pose_from_tum(s->f, T)) {
        diag.error(file, 0, where(*s) + ": zero or non-finite rotation of '" + s->parent + "' -> '" + cur + "'");
        return false;
      }
      if (!link.t.empty() && s->t_ns < link.t.back()) {
        diag.error(file, 0,
                   where(*s) + ": stamp of '" + s->parent + "' -> '" + cur + "' earlier than the previous one (" +
                       format_timestamp(link.t.back()) + "); /tf stamps must not decrease");
        return false;
      }
      link.t.push_back(s->t_ns);
      link.T.push_back(T);
    }
    cur = link.parent;
    chain.insert(chain.begin(), std::move(link));
  }

  // The first link (world -> ...) is the motion capture: one pose per sample.
  const Link& root = chain.front();
  for (std::size_t i = 1; i < root.t.size(); ++i) {
    if (root.t[i] == root.t[i - 1]) {
      diag.error(file, 0,
                 "two /tf transforms '" + root.parent + "' -> '" + root.child + "' at t=" +
                     format_timestamp(root.t[i]) + "; the ground truth needs increasing stamps");
      return false;
    }
  }
  out.clear();
  out.reserve(root.t.size());
  for (std::size_t i = 0; i < root.t.size(); ++i) {
    Pose T = root.T[i];
    for (std::size_t k = 1; k < chain.size(); ++k) {
      const Link& l = chain[k];
      // Latest sample at or before the time, else the first.
      const auto up = std::upper_bound(l.t.begin(), l.t.end(), root.t[i]);
      const std::size_t j = up == l.t.begin() ? 0 : static_cast<std::size_t>(up - l.t.begin()) - 1;
      T = T * l.T[j];
    }
    out.push_back(TimedPose{root.t[i], T, 0});
  }
  return true;
}

}  // namespace objslam::sim
