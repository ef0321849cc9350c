// Dataset replay backend (see replay.hpp).
#include "objslam/sim/replay.hpp"

#include <algorithm>
#include <cerrno>

#include "objslam/sim/pgm.hpp"

namespace objslam::sim {

bool PnmImageLoader::load_colour(const std::string& path, ColourImage& out, std::string& err) {
  PnmImage im;
  if (!read_pnm(path, im, err)) return false;
  if (im.sixteen_bit()) {
    err = "16-bit image where an 8-bit colour image was expected";
    return false;
  }
  out.width = im.width;
  out.height = im.height;
  out.format = im.channels == 3 ? hal::ColourView::Format::kRGB8 : hal::ColourView::Format::kGray8;
  out.data = im.bytes();
  return true;
}

bool PnmImageLoader::load_depth(const std::string& path, DepthImage& out, std::string& err) {
  PnmImage im;
  if (!read_pnm(path, im, err)) return false;
  if (im.channels != 1) {
    err = "depth must be a single-channel PGM";
    return false;
  }
  out.width = im.width;
  out.height = im.height;
  out.data = std::move(im.samples);
  return true;
}

ReplayCamera::ReplayCamera(const Dataset& ds, ImageLoader* loader, Diagnostics& diag, ReplayOptions opt)
    : ds_(ds), loader_(loader), diag_(diag), opt_(opt) {
  // Median frame period: a larger gap than 1.5 periods counts as dropped
  // frames of the recording (CameraStats::dropped_timestamp).
  std::vector<std::int64_t> d;
  for (std::size_t i = 1; i < ds.frames.size(); ++i) d.push_back(ds.frames[i].t_ns - ds.frames[i - 1].t_ns);
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    median_period_ns_ = d[d.size() / 2];
  }
}

int ReplayCamera::start() {
  if (ds_.has_images && opt_.load_colour && !loader_) return -EINVAL;
  started_ = true;
  return 0;
}

void ReplayCamera::stop() { started_ = false; }

bool ReplayCamera::load(const FrameRecord& f, std::string& bad, std::string& err) {
  const CameraModel& cam = ds_.camera;
  if (opt_.load_colour && !f.rgb.empty()) {
    if (!loader_->load_colour(f.rgb, colour_, err)) {
      bad = f.rgb;
      return false;
    }
    if (colour_.width != cam.K.width || colour_.height != cam.K.height) {
      bad = f.rgb;
      err = "image is " + std::to_string(colour_.width) + "x" + std::to_string(colour_.height) + ", camera is " +
            std::to_string(cam.K.width) + "x" + std::to_string(cam.K.height);
      return false;
    }
  }
  if (opt_.load_depth && !f.depth.empty()) {
    if (!loader_) {
      bad = f.depth;
      err = "no image loader";
      return false;
    }
    if (!loader_->load_depth(f.depth, depth_, err)) {
      bad = f.depth;
      return false;
    }
    if (depth_.width != cam.depth_width() || depth_.height != cam.depth_height()) {
      bad = f.depth;
      err = "depth image is " + std::to_string(depth_.width) + "x" + std::to_string(depth_.height) +
            ", camera expects " + std::to_string(cam.depth_width()) + "x" + std::to_string(cam.depth_height());
      return false;
    }
  }
  return true;
}

bool ReplayCamera::read(hal::RgbdFrame& frame) {
  if (!started_) return false;
  while (next_ < ds_.frames.size()) {
    const FrameRecord& f = ds_.frames[next_++];
    std::string bad, err;
    if (!load(f, bad, err)) {
      ++skipped_;
      ++stats_.dropped_sequence;
      diag_.warning(bad, 0, err + "; frame " + std::to_string(f.index) + " skipped");
      continue;
    }
    if (have_prev_ && median_period_ns_ > 0 && 2 * (f.t_ns - prev_t_ns_) > 3 * median_period_ns_)
      ++stats_.dropped_timestamp;
    have_prev_ = true;
    prev_t_ns_ = f.t_ns;
    frame = hal::RgbdFrame{};
    frame.t_ns = f.t_ns;
    frame.sequence = f.index;
    frame.intrinsics = ds_.camera.K;
    if (opt_.load_colour && !f.rgb.empty()) {
      frame.colour.format = colour_.format;
      frame.colour.data = colour_.data.data();
      frame.colour.width = colour_.width;
      frame.colour.height = colour_.height;
      frame.colour.stride_bytes = static_cast<std::size_t>(colour_.width) * static_cast<std::size_t>(colour_.channels());
    }
    if (opt_.load_depth && !f.depth.empty()) {
      frame.depth.kind = DepthView::Kind::kRawU16;
      frame.depth.data = depth_.data.data();
      frame.depth.width = depth_.width;
      frame.depth.height = depth_.height;
      frame.depth.stride_bytes = static_cast<std::size_t>(depth_.width) * sizeof(std::uint16_t);
      frame.depth.metres_per_unit = 1.0 / ds_.camera.depth_scale;
    }
    current_ = &f;
    ++stats_.delivered;
    return true;
  }
  current_ = nullptr;
  return false;
}

bool ReplayOdometry::update(const hal::RgbdFrame& frame, hal::OdometryMeasurement& out) {
  out = hal::OdometryMeasurement{};
  out.kind = hal::OdometryMeasurement::Kind::kAbsolute;
  out.t_ns = frame.t_ns;
  const FrameRecord* f = find_frame(ds_, frame.t_ns);
  if (!f) return false;
  const bool has = src_ == Source::kGroundtruth ? f->has_groundtruth : f->has_odometry;
  if (!has) return false;
  out.pose = src_ == Source::kGroundtruth ? f->groundtruth : f->odometry;
  out.valid = true;
  return true;
}

bool ReplayImu::read(std::int64_t t_ns, hal::ImuSample& out) {
  const auto& a = ds_.accelerometer;
  auto it = std::upper_bound(a.begin(), a.end(), t_ns, [](std::int64_t t, const TimedVec3& s) { return t < s.t_ns; });
  if (it == a.begin()) return false;
  --it;
  out.t_ns = it->t_ns;
  out.accel = it->v;
  return true;
}

bool ReplayDetector::detect(const hal::RgbdFrame& frame, hal::DetectionList& out) {
  out.clear();
  const FrameRecord* f = find_frame(ds_, frame.t_ns);
  if (!f) return false;
  for (const auto& d : f->detections) {
    if (!out.push_back(to_core(d))) ++refused_;
  }
  return true;
}

}  // namespace objslam::sim
