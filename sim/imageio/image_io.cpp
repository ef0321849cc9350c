// OpenCV image decoding for datasets (see image_io.hpp).
#include "objslam/sim/image_io.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "objslam/io/csv.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {
namespace {
/// Reads and decodes an image file as stored (IMREAD_UNCHANGED); false with err.
bool decode(const std::string& path, cv::Mat& m, std::string& err) {
  if (!path_exists(path)) {
    err = "cannot open";
    return false;
  }
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    err = std::string("cannot decode: ") + e.what();
    return false;
  }
  if (m.empty()) {
    err = "cannot decode image (corrupt or unsupported)";
    return false;
  }
  return true;
}
}  // namespace

bool OpenCvImageLoader::load_colour(const std::string& path, ColourImage& out, std::string& err) {
  cv::Mat m;
  if (!decode(path, m, err)) return false;
  if (m.depth() != CV_8U) {
    err = "colour image is not 8-bit";
    return false;
  }
  if (m.channels() == 4) {
    cv::Mat bgr;
    cv::Mat planes[4];
    cv::split(m, planes);
    cv::merge(planes, 3, bgr);
    m = bgr;
  }
  if (m.channels() != 1 && m.channels() != 3) {
    err = "colour image has " + std::to_string(m.channels()) + " channels";
    return false;
  }
  if (!m.isContinuous()) m = m.clone();
  out.width = m.cols;
  out.height = m.rows;
  out.format = m.channels() == 3 ? hal::ColourView::Format::kBGR8 : hal::ColourView::Format::kGray8;
  out.data.assign(m.data, m.data + m.total() * m.elemSize());
  return true;
}

bool OpenCvImageLoader::load_depth(const std::string& path, DepthImage& out, std::string& err) {
  cv::Mat m;
  if (!decode(path, m, err)) return false;
  if (m.type() != CV_16UC1) {
    err = "depth image is not single-channel 16-bit";
    return false;
  }
  if (!m.isContinuous()) m = m.clone();
  out.width = m.cols;
  out.height = m.rows;
  const auto* p = reinterpret_cast<const std::uint16_t*>(m.data);
  out.data.assign(p, p + m.total());
  return true;
}

std::size_t check_dataset_images(const Dataset& ds, ImageLoader& loader, Diagnostics& diag) {
  std::size_t bad = 0;
  ColourImage c;
  DepthImage d;
  for (const auto& f : ds.frames) {
    std::string err, path;
    bool ok = true;
    if (!f.rgb.empty()) {
      if (!loader.load_colour(f.rgb, c, err)) {
        ok = false, path = f.rgb;
      } else if (c.width != ds.camera.K.width || c.height != ds.camera.K.height) {
        ok = false, path = f.rgb;
        err = "image is " + std::to_string(c.width) + "x" + std::to_string(c.height) + ", camera is " +
              std::to_string(ds.camera.K.width) + "x" + std::to_string(ds.camera.K.height);
      }
    }
    if (ok && !f.depth.empty()) {
      if (!loader.load_depth(f.depth, d, err)) {
        ok = false, path = f.depth;
      } else if (d.width != ds.camera.depth_width() || d.height != ds.camera.depth_height()) {
        ok = false, path = f.depth;
        err = "depth image is " + std::to_string(d.width) + "x" + std::to_string(d.height) + ", camera expects " +
              std::to_string(ds.camera.depth_width()) + "x" + std::to_string(ds.camera.depth_height());
      }
    }
    if (!ok) {
      ++bad;
      diag.warning(path, 0, err + "; frame " + std::to_string(f.index) + " will be skipped");
    }
  }
  return bad;
}

}  // namespace objslam::sim
