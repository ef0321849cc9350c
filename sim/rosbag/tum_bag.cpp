// TUM RGB-D bags: reading one into a Dataset, writing one from a dataset
// folder (rosbag.hpp). Reader and writer share this one file because the
// rosbag headers (boost) cost ~10 s of compile time per file.
//
// rosbag reports bad input by throwing (BagException, the serializer's
// StreamOverrunException, std::bad_alloc for absurd sizes); every call into
// it is inside a try block here, and nothing throws out of these functions.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

#include "objslam/io/csv.hpp"
#include "objslam/io/detections.hpp"
#include "objslam/sim/rosbag.hpp"
#include "objslam/sim/rosbag_image.hpp"

namespace objslam::sim {
namespace {

// The depth units of a bag's frames: TUM's 5000 per metre (rosbag.hpp).
constexpr double kDepthScale = 5000.0;

std::string strip_slash(const std::string& frame) {
  std::size_t i = 0;
  while (i < frame.size() && frame[i] == '/') ++i;
  return frame.substr(i);
}

std::int64_t stamp_ns(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nsec);
}

/// "TOPIC message N (t=S)": where a message is at fault.
std::string where(const std::string& topic, std::size_t n, std::int64_t t_ns) {
  return topic + " message " + std::to_string(n) + " (t=" + format_timestamp(t_ns) + ")";
}

/// Image key "BAG:TOPIC#N" -> N (1-based); 0 if it is not one.
std::size_t key_index(const std::string& key) {
  const std::size_t hash = key.rfind('#');
  if (hash == std::string::npos) return 0;
  int n = 0;
  if (!parse_int(key.substr(hash + 1), n) || n <= 0) return 0;
  return static_cast<std::size_t>(n);
}

bool host_big_endian() {
  const std::uint16_t one = 1;
  std::uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 0;
}

/// Rows of `msg` with `bpp` bytes per pixel, checked against its size; false with err.
bool check_rows(const sensor_msgs::Image& msg, std::size_t bpp, std::string& err) {
  const std::size_t row = static_cast<std::size_t>(msg.width) * bpp;
  if (msg.width == 0 || msg.height == 0) return err = "empty image", false;
  if (msg.step < row) return err = "step " + std::to_string(msg.step) + " < width x " + std::to_string(bpp), false;
  if (msg.data.size() < static_cast<std::size_t>(msg.step) * (msg.height - 1) + row)
    return err = "data holds " + std::to_string(msg.data.size()) + " bytes, fewer than " + std::to_string(msg.height) +
                 " rows of " + std::to_string(msg.step),
           false;
  return true;
}

}  // namespace

bool decode_colour_image(const sensor_msgs::Image& msg, ColourImage& out, std::string& err) {
  std::size_t ch = 3;
  if (msg.encoding == "rgb8") {
    out.format = hal::ColourView::Format::kRGB8;
  } else if (msg.encoding == "bgr8") {
    out.format = hal::ColourView::Format::kBGR8;
  } else if (msg.encoding == "mono8") {
    out.format = hal::ColourView::Format::kGray8;
    ch = 1;
  } else {
    return err = "colour encoding '" + msg.encoding + "' not supported (rgb8, bgr8, mono8)", false;
  }
  if (!check_rows(msg, ch, err)) return false;
  out.width = static_cast<int>(msg.width);
  out.height = static_cast<int>(msg.height);
  const std::size_t row = static_cast<std::size_t>(msg.width) * ch;
  out.data.resize(row * msg.height);
  for (std::size_t r = 0; r < msg.height; ++r)
    std::memcpy(out.data.data() + r * row, msg.data.data() + r * msg.step, row);
  return true;
}

bool decode_depth_image(const sensor_msgs::Image& msg, DepthImage& out, std::string& err) {
  const bool f32 = msg.encoding == "32FC1";
  if (!f32 && msg.encoding != "16UC1" && msg.encoding != "mono16")
    return err = "depth encoding '" + msg.encoding + "' not supported (32FC1 metres, 16UC1 millimetres)", false;
  const std::size_t bpp = f32 ? 4 : 2;
  if (!check_rows(msg, bpp, err)) return false;
  const bool swap = (msg.is_bigendian != 0) != host_big_endian();
  out.width = static_cast<int>(msg.width);
  out.height = static_cast<int>(msg.height);
  out.data.resize(static_cast<std::size_t>(msg.width) * msg.height);
  for (std::size_t r = 0; r < msg.height; ++r) {
    const std::uint8_t* src = msg.data.data() + r * msg.step;
    for (std::size_t c = 0; c < msg.width; ++c) {
      std::uint8_t b[4];
      std::memcpy(b, src + c * bpp, bpp);
      if (swap) std::reverse(b, b + bpp);
      std::uint16_t raw = 0;
      if (f32) {
        float m;
        std::memcpy(&m, b, 4);
        const double units = static_cast<double>(m) * kDepthScale;
        // NaN fails both tests: no depth, as 0 in a TUM depth PNG. The
        // bound is the last value that rounds to 65535 (65535 / 5000 as a
        // float is a little above 65535 units).
        if (units > 0 && units < 65535.5) raw = static_cast<std::uint16_t>(std::lround(units));
      } else {
        std::uint16_t mm;
        std::memcpy(&mm, b, 2);
        if (mm <= 65535 / 5) raw = static_cast<std::uint16_t>(mm * 5);  // 5000 units per metre
      }
      out.data[r * msg.width + c] = raw;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------

struct BagDataset::Impl final : ImageLoader {
  std::string path;
  rosbag::Bag bag;
  // The image messages by 1-based index on their topic (index 0 unused);
  // decoded when the replay asks, while the bag stays open.
  std::vector<rosbag::MessageInstance> rgb, depth;

  boost::shared_ptr<sensor_msgs::Image> image(const std::vector<rosbag::MessageInstance>& v, const std::string& key,
                                               std::string& err) {
    const std::size_t n = key_index(key);
    if (n == 0 || n > v.size()) return err = "not an image of this bag", nullptr;
    try {
      auto msg = v[n - 1].instantiate<sensor_msgs::Image>();
      if (!msg) err = "not a sensor_msgs/Image";
      return msg;
    } catch (const std::exception& e) {
      err = std::string("unreadable message: ") + e.what();
    } catch (...) {
      err = "unreadable message";
    }
    return nullptr;
  }

  bool load_colour(const std::string& key, ColourImage& out, std::string& err) override {
    const auto msg = image(rgb, key, err);
    return msg && decode_colour_image(*msg, out, err);
  }

  bool load_depth(const std::string& key, DepthImage& out, std::string& err) override {
    const auto msg = image(depth, key, err);
    return msg && decode_depth_image(*msg, out, err);
  }
};

BagDataset::BagDataset() : impl_(std::make_unique<Impl>()) {}
BagDataset::~BagDataset() = default;
ImageLoader& BagDataset::images() { return *impl_; }

namespace {

/// What a scan of the bag's messages collects (everything but the pixels).
struct BagScan {
  std::vector<TimedPath> rgb, depth;
  std::string frame_id;  ///< of the first rgb image, without '/'
  bool have_camera = false;
  CameraModel camera;
  std::vector<TfSample> tf;
  std::vector<TimedVec3> accel;
};

struct TopicCheck {
  const std::string* topic;
  std::vector<std::string> types;  ///< accepted datatypes (tf has two names)
  const char* md5;
};

/// Every connection of the topics we read has the expected type; false with errors.
bool check_types(rosbag::Bag& bag, const std::string& file, const std::vector<TopicCheck>& checks, Diagnostics& diag) {
  rosbag::View all(bag);
  bool ok = true;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    for (const auto& chk : checks) {
      if (c->topic != *chk.topic) continue;
      if (std::find(chk.types.begin(), chk.types.end(), c->datatype) == chk.types.end() || c->md5sum != chk.md5) {
        diag.error(file, 0, "topic " + c->topic + " has type " + c->datatype + " (md5 " + c->md5sum + "), expected " +
                                chk.types.front());
        ok = false;
      }
    }
  }
  return ok;
}

/// "a (type), b (type)": the bag's topics, for a message about a missing one.
std::string topic_list(rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::map<std::string, std::string> topics;  // sorted: a stable message
  for (const rosbag::ConnectionInfo* c : all.getConnections()) topics[c->topic] = c->datatype;
  std::string s;
  for (const auto& kv : topics) s += (s.empty() ? "" : ", ") + kv.first + " (" + kv.second + ")";
  return s.empty() ? "none" : s;
}

/// Per-topic message counter and the increasing-stamp rule of rgb, depth and imu.
struct TopicOrder {
  std::size_t n = 0;
  bool have = false;
  std::int64_t last = 0;
  /// False (with an error) when t is not after the previous stamp.
  bool next(const std::string& file, const std::string& topic, std::int64_t t, Diagnostics& diag) {
    if (have && t <= last) {
      diag.error(file, 0,
                 where(topic, n, t) + ": stamp " + (t == last ? "equal to" : "earlier than") +
                     " the previous message's (" + format_timestamp(last) + "); stamps must increase");
      return false;
    }
    have = true;
    last = t;
    return true;
  }
};

bool camera_from_info(const sensor_msgs::CameraInfo& ci, CameraModel& cam) {
  cam = CameraModel{};
  cam.K.fx = ci.K[0];
  cam.K.fy = ci.K[4];
  cam.K.cx = ci.K[2];
  cam.K.cy = ci.K[5];
  cam.K.width = static_cast<int>(ci.width);
  cam.K.height = static_cast<int>(ci.height);
  cam.depth_scale = kDepthScale;
  cam.source = "bag camera_info";
  return cam.valid() && std::isfinite(cam.K.cx) && std::isfinite(cam.K.cy);
}

/// Reads every message of the five topics but keeps only stamps, ids and
/// the small messages; images are kept as MessageInstance. False with errors.
bool scan_bag(BagDataset::Impl& impl, const BagTopics& tp, BagScan& scan, Diagnostics& diag) {
  const std::string& file = impl.path;
  std::vector<std::string> topics{tp.rgb, tp.depth, tp.camera_info, tp.tf, tp.imu};
  rosbag::View view(impl.bag, rosbag::TopicQuery(topics));
  TopicOrder o_rgb, o_depth, o_imu;
  std::size_t n_info = 0, n_tf = 0;
  bool camera_change_reported = false, frame_change_reported = false;
  std::string last_read = "the first message";
  try {
    for (const rosbag::MessageInstance& m : view) {
      const std::string& topic = m.getTopic();
      if (topic == tp.rgb || topic == tp.depth) {
        const bool is_rgb = topic == tp.rgb;
        TopicOrder& ord = is_rgb ? o_rgb : o_depth;
        ++ord.n;
        const auto img = m.instantiate<sensor_msgs::Image>();
        if (!img) continue;  // wrong type: reported by check_types
        const std::int64_t t = stamp_ns(img->header.stamp);
        if (!ord.next(file, topic, t, diag)) return false;
        (is_rgb ? impl.rgb : impl.depth).push_back(m);
        (is_rgb ? scan.rgb : scan.depth).push_back(TimedPath{t, file + ":" + topic + "#" + std::to_string(ord.n), 0});
        if (is_rgb) {
          const std::string id = strip_slash(img->header.frame_id);
          if (ord.n == 1) {
            scan.frame_id = id;
          } else if (id != scan.frame_id && !frame_change_reported) {
            diag.warning(file, 0, where(topic, ord.n, t) + ": frame_id '" + id + "', earlier '" + scan.frame_id +
                                      "'; the ground truth follows the first");
            frame_change_reported = true;
          }
        }
        last_read = where(topic, ord.n, t);
      } else if (topic == tp.camera_info) {
        ++n_info;
        const auto ci = m.instantiate<sensor_msgs::CameraInfo>();
        if (!ci) continue;
        CameraModel cam;
        const std::int64_t t = stamp_ns(ci->header.stamp);
        if (!camera_from_info(*ci, cam)) {
          diag.warning(file, 0, where(topic, n_info, t) + ": no usable K and image size; ignored");
        } else if (!scan.have_camera) {
          scan.camera = cam;
          scan.have_camera = true;
        } else if (!camera_change_reported &&
                   (cam.K.fx != scan.camera.K.fx || cam.K.fy != scan.camera.K.fy || cam.K.cx != scan.camera.K.cx ||
                    cam.K.cy != scan.camera.K.cy || cam.K.width != scan.camera.K.width ||
                    cam.K.height != scan.camera.K.height)) {
          diag.warning(file, 0, where(topic, n_info, t) + ": intrinsics differ from the first camera_info's; the first are used");
          camera_change_reported = true;
        }
        last_read = where(topic, n_info, t);
      } else if (topic == tp.tf) {
        ++n_tf;
        const auto tf = m.instantiate<tf2_msgs::TFMessage>();
        if (!tf) continue;
        for (const auto& tr : tf->transforms) {
          TfSample s;
          s.t_ns = stamp_ns(tr.header.stamp);
          s.parent = strip_slash(tr.header.frame_id);
          s.child = strip_slash(tr.child_frame_id);
          const auto& v = tr.transform.translation;
          const auto& q = tr.transform.rotation;
          const double f[7] = {v.x, v.y, v.z, q.x, q.y, q.z, q.w};
          std::copy(f, f + 7, s.f);
          s.message = n_tf;
          scan.tf.push_back(std::move(s));
        }
        last_read = "/tf message " + std::to_string(n_tf);
      } else if (topic == tp.imu) {
        ++o_imu.n;
        const auto imu = m.instantiate<sensor_msgs::Imu>();
        if (!imu) continue;
        const std::int64_t t = stamp_ns(imu->header.stamp);
        if (!o_imu.next(file, topic, t, diag)) return false;
        const auto& a = imu->linear_acceleration;
        scan.accel.push_back(TimedVec3{t, Vec3(a.x, a.y, a.z), 0});
        last_read = where(topic, o_imu.n, t);
      }
    }
  } catch (const std::exception& e) {
    diag.error(file, 0, "unreadable after " + last_read + ": " + e.what());
    return false;
  } catch (...) {
    diag.error(file, 0, "unreadable after " + last_read);
    return false;
  }
  return true;
}

}  // namespace

bool BagDataset::open(const std::string& path, const BagReadOptions& opt, Diagnostics& diag) {
  ds_ = Dataset{};
  ds_.dir = path;
  impl_ = std::make_unique<Impl>();
  impl_->path = path;
  const std::size_t errors_before = diag.errors(), warnings_before = diag.warnings();
  const BagTopics& tp = opt.topics;
  BagScan scan;
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    diag.error(path, 0, "bag has no index (recording interrupted?); `rosbag reindex` can rebuild it");
    return false;
  } catch (const std::exception& e) {
    diag.error(path, 0, std::string("cannot read as a ROS 1 bag (truncated, or not a bag): ") + e.what());
    return false;
  } catch (...) {
    diag.error(path, 0, "cannot read as a ROS 1 bag");
    return false;
  }
  try {
    const std::vector<TopicCheck> checks{
        {&tp.rgb, {"sensor_msgs/Image"}, ros::message_traits::MD5Sum<sensor_msgs::Image>::value()},
        {&tp.depth, {"sensor_msgs/Image"}, ros::message_traits::MD5Sum<sensor_msgs::Image>::value()},
        {&tp.camera_info, {"sensor_msgs/CameraInfo"}, ros::message_traits::MD5Sum<sensor_msgs::CameraInfo>::value()},
        {&tp.tf, {"tf2_msgs/TFMessage", "tf/tfMessage"}, ros::message_traits::MD5Sum<tf2_msgs::TFMessage>::value()},
        {&tp.imu, {"sensor_msgs/Imu"}, ros::message_traits::MD5Sum<sensor_msgs::Imu>::value()}};
    if (!check_types(impl_->bag, path, checks, diag)) return false;
    if (!scan_bag(*impl_, tp, scan, diag)) return false;
    if (scan.rgb.empty()) {
      diag.error(path, 0, "no messages on " + tp.rgb + " (topics in the bag: " + topic_list(impl_->bag) + ")");
      return false;
    }
  } catch (const std::exception& e) {
    diag.error(path, 0, std::string("unreadable index: ") + e.what());
    return false;
  }

  LoadOptions lo;
  lo.max_diff_ns = opt.max_diff_ns;
  lo.strict = opt.strict;
  if (!opt.camera.empty()) {
    if (!resolve_camera("", opt.camera, ds_.camera, diag)) return false;
  } else if (scan.have_camera) {
    ds_.camera = scan.camera;
  } else {
    diag.error(path, 0, "no usable " + tp.camera_info + " message (give --camera fr1|fr2|fr3|camera.csv)");
    return false;
  }
  std::vector<DetectionRow> dets;
  if (!opt.detections.empty()) {
    DetectionReadOptions dopt;
    dopt.labels = opt.labels;
    if (!read_detections_csv(opt.detections, dopt, dets, diag)) return false;
    ds_.detections_read = dets.size();
  }
  add_rgb_frames(ds_, "", scan.rgb);
  if (!scan.depth.empty()) {
    attach_depth(ds_, "", scan.depth, path, lo, diag);
  } else {
    diag.warning(path, 0, "no messages on " + tp.depth + ": a monocular run");
  }
  // Ground truth: an error when the run needs it, else a warning (the run
  // goes on with another odometry and eval has no trajectory to compare).
  Diagnostics tf_diag;
  if (compose_tf_chain(scan.tf, strip_slash(tp.world_frame), scan.frame_id, path, ds_.groundtruth, tf_diag))
    attach_groundtruth(ds_, lo);
  for (const auto& d : tf_diag.items()) {
    if (d.level == Diagnostic::Level::kError && !opt.require_groundtruth)
      diag.warning(d.file, d.line, d.message + "; no ground truth");
    else if (d.level == Diagnostic::Level::kError)
      diag.error(d.file, d.line, d.message);
    else
      diag.warning(d.file, d.line, d.message);
  }
  ds_.accelerometer = std::move(scan.accel);
  attach_detections(ds_, opt.detections, dets, lo, diag);
  for (std::size_t i = 0; i < ds_.frames.size(); ++i) ds_.frames[i].index = i;
  ds_.ok = diag.errors() == errors_before && (!opt.strict || diag.warnings() == warnings_before);
  return ds_.ok;
}

// ---------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------

namespace {

ros::Time ros_time(std::int64_t t_ns) {
  return ros::Time(static_cast<std::uint32_t>(t_ns / 1'000'000'000), static_cast<std::uint32_t>(t_ns % 1'000'000'000));
}

// TUM's frame names (with their leading '/', as in its bags).
const char* const kWorld = "/world";
const char* const kCameraLink = "/openni_camera";
const char* const kRgbFrame = "/openni_rgb_optical_frame";
const char* const kDepthFrame = "/openni_depth_optical_frame";

sensor_msgs::CameraInfo camera_info(const CameraModel& cam, const ros::Time& t) {
  sensor_msgs::CameraInfo ci;
  ci.header.stamp = t;
  ci.header.frame_id = kRgbFrame;
  ci.width = static_cast<std::uint32_t>(cam.K.width);
  ci.height = static_cast<std::uint32_t>(cam.K.height);
  ci.distortion_model = "plumb_bob";
  ci.D.assign(5, 0.0);
  ci.K = {cam.K.fx, 0, cam.K.cx, 0, cam.K.fy, cam.K.cy, 0, 0, 1};
  ci.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ci.P = {cam.K.fx, 0, cam.K.cx, 0, 0, cam.K.fy, cam.K.cy, 0, 0, 0, 1, 0};
  return ci;
}

geometry_msgs::TransformStamped transform(const ros::Time& t, const char* parent, const char* child, const double f[7]) {
  geometry_msgs::TransformStamped tr;
  tr.header.stamp = t;
  tr.header.frame_id = parent;
  tr.child_frame_id = child;
  tr.transform.translation.x = f[0];
  tr.transform.translation.y = f[1];
  tr.transform.translation.z = f[2];
  tr.transform.rotation.x = f[3];
  tr.transform.rotation.y = f[4];
  tr.transform.rotation.z = f[5];
  tr.transform.rotation.w = f[6];
  return tr;
}

/// An image message without its pixels: `bpp` bytes per pixel, rows packed,
/// in the host's byte order.
sensor_msgs::Image image_message(const ros::Time& t, std::uint32_t seq, const char* frame, int width, int height,
                                 const char* encoding, std::uint32_t bpp) {
  sensor_msgs::Image im;
  im.header.stamp = t;
  im.header.seq = seq;
  im.header.frame_id = frame;
  im.width = static_cast<std::uint32_t>(width);
  im.height = static_cast<std::uint32_t>(height);
  im.encoding = encoding;
  im.is_bigendian = host_big_endian() ? 1 : 0;
  im.step = im.width * bpp;
  return im;
}

/// A message to write: its stamp, topic kind and index into its list.
struct Pending {
  std::int64_t t_ns;
  int kind;  // 0 rgb (+ camera_info), 1 depth, 2 tf, 3 imu
  std::size_t i;
};

/// What write_tum_bag puts in a bag: the folder's camera and lists, and the
/// order of their messages.
struct FolderStreams {
  CameraModel cam;
  std::vector<TimedPath> rgb, depth;
  std::vector<TumFields> gt;
  std::vector<TimedVec3> accel;
  std::vector<Pending> order;
};

/// Reads the folder's camera and lists; false (errors in diag) when one
/// cannot be read or a stamp is not after 0.
bool read_folder_streams(const std::string& dir, FolderStreams& s, Diagnostics& diag) {
  const std::size_t errors_before = diag.errors();
  if (!resolve_camera(dir, "", s.cam, diag)) return false;
  if (!read_tum_list(join_path(dir, "rgb.txt"), s.rgb, diag)) return false;
  const std::string depth_txt = join_path(dir, "depth.txt"), gt_txt = join_path(dir, "groundtruth.txt"),
                    acc_txt = join_path(dir, "accelerometer.txt");
  if (path_exists(depth_txt)) read_tum_list(depth_txt, s.depth, diag);
  if (path_exists(gt_txt)) read_tum_fields(gt_txt, s.gt, diag);
  if (path_exists(acc_txt)) read_tum_vec3(acc_txt, s.accel, diag);
  if (diag.errors() != errors_before) return false;

  std::vector<Pending>& order = s.order;
  for (std::size_t i = 0; i < s.rgb.size(); ++i) order.push_back({s.rgb[i].t_ns, 0, i});
  for (std::size_t i = 0; i < s.depth.size(); ++i) order.push_back({s.depth[i].t_ns, 1, i});
  for (std::size_t i = 0; i < s.gt.size(); ++i) order.push_back({s.gt[i].t_ns, 2, i});
  for (std::size_t i = 0; i < s.accel.size(); ++i) order.push_back({s.accel[i].t_ns, 3, i});
  // Record time = stamp, as a recording would have it; ties in a fixed order.
  std::stable_sort(order.begin(), order.end(), [](const Pending& a, const Pending& b) {
    return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.kind < b.kind;
  });
  for (const auto& p : order) {
    if (p.t_ns <= 0) {
      diag.error(dir, 0, "timestamp " + format_timestamp(p.t_ns) + " is not after 0, which a bag cannot hold");
      return false;
    }
  }
  return true;
}

/// /tf under the type name TUM's bags carry (ROS 1's tf/tfMessage, the same
/// definition and md5 as tf2_msgs/TFMessage), which readers must accept.
boost::shared_ptr<ros::M_string> tf_connection_header() {
  auto h = boost::make_shared<ros::M_string>();
  (*h)["type"] = "tf/tfMessage";
  (*h)["md5sum"] = ros::message_traits::MD5Sum<tf2_msgs::TFMessage>::value();
  (*h)["message_definition"] = ros::message_traits::Definition<tf2_msgs::TFMessage>::value();
  (*h)["callerid"] = "/objslam_synth";
  return h;
}

/// Writes the folder's messages, one at a time, into an open bag.
struct BagMessageWriter {
  BagMessageWriter(const std::string& folder, const FolderStreams& streams, ImageLoader& images, Diagnostics& d,
                   rosbag::Bag& out)
      : dir(folder), s(streams), loader(images), diag(d), bag(out) {}

  const std::string& dir;
  const FolderStreams& s;
  ImageLoader& loader;
  Diagnostics& diag;
  rosbag::Bag& bag;
  const BagTopics tp{};
  const boost::shared_ptr<ros::M_string> tf_header = tf_connection_header();
  ColourImage colour;
  DepthImage d16;
  std::uint32_t seq_rgb = 0, seq_depth = 0, seq_imu = 0;

  /// False (an error in diag) when an image cannot be loaded.
  bool write(const Pending& p) {
    const ros::Time t = ros_time(p.t_ns);
    if (p.kind == 0) return write_rgb(t, p.i);
    if (p.kind == 1) return write_depth(t, p.i);
    if (p.kind == 2) {
      write_tf(t, p.i);
    } else {
      write_imu(t, p.i);
    }
    return true;
  }

  bool write_rgb(const ros::Time& t, std::size_t i) {
    const std::string file = join_path(dir, s.rgb[i].path);
    std::string err;
    if (!loader.load_colour(file, colour, err)) {
      diag.error(file, 0, err);
      return false;
    }
    const char* enc = colour.format == hal::ColourView::Format::kGray8   ? "mono8"
                      : colour.format == hal::ColourView::Format::kBGR8 ? "bgr8"
                                                                         : "rgb8";
    sensor_msgs::Image im = image_message(t, seq_rgb++, kRgbFrame, colour.width, colour.height, enc,
                                          static_cast<std::uint32_t>(colour.channels()));
    im.data = colour.data;
    bag.write(tp.rgb, t, im);
    bag.write(tp.camera_info, t, camera_info(s.cam, t));
    return true;
  }

  bool write_depth(const ros::Time& t, std::size_t i) {
    const std::string file = join_path(dir, s.depth[i].path);
    std::string err;
    if (!loader.load_depth(file, d16, err)) {
      diag.error(file, 0, err);
      return false;
    }
    sensor_msgs::Image im = image_message(t, seq_depth++, kDepthFrame, d16.width, d16.height, "32FC1", 4);
    im.data.resize(d16.data.size() * 4);
    for (std::size_t k = 0; k < d16.data.size(); ++k) {
      // TUM's float depth: metres, NaN where the sensor gave none.
      const float m = d16.data[k] == 0 ? std::nanf("")
                                       : static_cast<float>(static_cast<double>(d16.data[k]) / s.cam.depth_scale);
      std::memcpy(im.data.data() + 4 * k, &m, 4);
    }
    bag.write(tp.depth, t, im);
    return true;
  }

  void write_tf(const ros::Time& t, std::size_t i) {
    // The folder's numbers as parsed (not a rotation matrix turned back
    // into a quaternion), so that the bag's ground truth is the folder's.
    const double identity[7] = {0, 0, 0, 0, 0, 0, 1};
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(transform(t, kWorld, kCameraLink, s.gt[i].v));
    tf.transforms.push_back(transform(t, kCameraLink, kRgbFrame, identity));
    bag.write(tp.tf, t, tf, tf_header);
  }

  void write_imu(const ros::Time& t, std::size_t i) {
    sensor_msgs::Imu imu;
    imu.header.stamp = t;
    imu.header.seq = seq_imu++;
    imu.header.frame_id = kCameraLink;
    imu.orientation_covariance[0] = -1;  // REP 145: no orientation estimate
    imu.linear_acceleration.x = s.accel[i].v.x();
    imu.linear_acceleration.y = s.accel[i].v.y();
    imu.linear_acceleration.z = s.accel[i].v.z();
    bag.write(tp.imu, t, imu);
  }
};

}  // namespace

bool write_tum_bag(const std::string& dir, const std::string& bag_path, ImageLoader& loader, Diagnostics& diag) {
  FolderStreams s;
  if (!read_folder_streams(dir, s, diag)) return false;
  const std::string tmp = bag_path + ".partial";
  bool written = false;
  try {
    rosbag::Bag bag;
    bag.open(tmp, rosbag::bagmode::Write);
    BagMessageWriter w(dir, s, loader, diag, bag);
    written = true;
    for (const auto& p : s.order)
      if (!(written = w.write(p))) break;
    bag.close();
  } catch (const std::exception& e) {
    diag.error(bag_path, 0, std::string("cannot write the bag: ") + e.what());
    written = false;
  }
  if (!written) {
    std::remove(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), bag_path.c_str()) != 0) {
    diag.error(bag_path, 0, std::string("cannot rename ") + tmp + ": " + std::strerror(errno));
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace objslam::sim
