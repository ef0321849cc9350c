#pragma once
// Dataset replay backend: the hal interfaces served from a loaded Dataset,
// in lockstep. The backend owns the clock: each read() delivers the next
// frame in dataset order with t_ns = the dataset's timestamp; nothing is
// dropped for lateness. A frame whose images cannot be used (missing or
// corrupt file, wrong size for the camera) is reported to Diagnostics
// ("path: ...; frame skipped"), counted in CameraStats::dropped_sequence
// (sequence = dataset frame index, so the gap is visible) and skipped.
// A timestamp gap over 1.5 median frame periods between delivered frames
// (frames dropped by the recording, or skipped here) counts in
// CameraStats::dropped_timestamp.
//
// Image decoding is injected (ImageLoader): PnmImageLoader here decodes
// binary PGM/PPM without OpenCV (cross-built golden tests); sim/imageio's
// OpenCvImageLoader adds PNG/JPEG.
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/hal/hal.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/sim/dataset.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim {

struct ColourImage {
  int width = 0, height = 0;
  hal::ColourView::Format format = hal::ColourView::Format::kNone;
  std::vector<std::uint8_t> data;  ///< rows packed (stride = width * channels)
  int channels() const { return format == hal::ColourView::Format::kGray8 ? 1 : 3; }
};

struct DepthImage {
  int width = 0, height = 0;
  std::vector<std::uint16_t> data;  ///< raw units, rows packed
};

class ImageLoader {
 public:
  virtual ~ImageLoader() = default;
  /// False with `err` (without the path) when the file is missing or corrupt.
  virtual bool load_colour(const std::string& path, ColourImage& out, std::string& err) = 0;
  virtual bool load_depth(const std::string& path, DepthImage& out, std::string& err) = 0;
};

/// .pgm (P5, 8-bit grey or 16-bit) and .ppm (P6, 8-bit RGB); 16-bit PGM for depth.
class PnmImageLoader : public ImageLoader {
 public:
  bool load_colour(const std::string& path, ColourImage& out, std::string& err) override;
  bool load_depth(const std::string& path, DepthImage& out, std::string& err) override;
};

struct ReplayOptions {
  bool load_colour = true;  ///< false: frames carry no colour image (faster)
  bool load_depth = true;   ///< false: monocular run even if depth exists
};

/// hal::Camera over the dataset's frames. Frames without rgb paths
/// (detections-only datasets) are delivered without images.
class ReplayCamera : public hal::Camera {
 public:
  /// `ds`, `loader` and `diag` must outlive the camera; loader may be null
  /// when the dataset has no images.
  ReplayCamera(const Dataset& ds, ImageLoader* loader, Diagnostics& diag, ReplayOptions opt = {});
  int start() override;
  void stop() override;
  bool read(hal::RgbdFrame& frame) override;
  hal::CameraStats stats() const override { return stats_; }
  bool at_end() const override { return next_ >= ds_.frames.size(); }
  const char* name() const override { return "replay"; }
  /// Dataset frame delivered by the last successful read(), or nullptr.
  const FrameRecord* current() const { return current_; }
  std::size_t skipped() const { return skipped_; }

 private:
  bool load(const FrameRecord& f, std::string& bad_path, std::string& err);
  const Dataset& ds_;
  ImageLoader* loader_;
  Diagnostics& diag_;
  ReplayOptions opt_;
  std::size_t next_ = 0;
  bool started_ = false;
  const FrameRecord* current_ = nullptr;
  hal::CameraStats stats_;
  std::size_t skipped_ = 0;
  std::int64_t median_period_ns_ = 0;
  std::int64_t prev_t_ns_ = 0;
  bool have_prev_ = false;
  ColourImage colour_;
  DepthImage depth_;
};

/// hal::OdometrySource: absolute T_w_c of the frame from groundtruth.txt
/// (kGroundtruth) or odometry.txt (kOdometry); invalid (false) when the frame
/// has none associated.
class ReplayOdometry : public hal::OdometrySource {
 public:
  enum class Source { kGroundtruth, kOdometry };
  ReplayOdometry(const Dataset& ds, Source src) : ds_(ds), src_(src) {}
  bool update(const hal::RgbdFrame& frame, hal::OdometryMeasurement& out) override;
  const char* name() const override { return src_ == Source::kGroundtruth ? "replay-groundtruth" : "replay-odometry"; }

 private:
  const Dataset& ds_;
  Source src_;
};

/// hal::Imu over accelerometer.txt: newest sample at or before t_ns.
class ReplayImu : public hal::Imu {
 public:
  explicit ReplayImu(const Dataset& ds) : ds_(ds) {}
  bool read(std::int64_t t_ns, hal::ImuSample& out) override;
  const char* name() const override { return "replay-accelerometer"; }

 private:
  const Dataset& ds_;
};

/// hal::Detector returning the dataset's detections of the frame (matched by
/// exact t_ns). Detections beyond the list's capacity are counted in refused().
class ReplayDetector : public hal::Detector {
 public:
  explicit ReplayDetector(const Dataset& ds) : ds_(ds) {}
  bool detect(const hal::RgbdFrame& frame, hal::DetectionList& out) override;
  const char* name() const override { return "replay-detections"; }
  std::uint64_t refused() const { return refused_; }

 private:
  const Dataset& ds_;
  std::uint64_t refused_ = 0;
};

}  // namespace objslam::sim
