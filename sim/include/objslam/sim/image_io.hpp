#pragma once
// Image decoding with OpenCV (native build only; sim/io stays OpenCV-free).
// OpenCvImageLoader is the ImageLoader for PNG/JPEG datasets (TUM, 3RScan);
// .pgm/.ppm go through the same code path as PnmImageLoader would give.
// Colour arrives as BGR8 (OpenCV order; 8-bit grey as kGray8); depth must be
// a single-channel 16-bit image (TUM .png, 3RScan .depth.pgm).
#include <string>

#include "objslam/sim/dataset.hpp"
#include "objslam/sim/replay.hpp"

namespace objslam::sim {

class OpenCvImageLoader : public ImageLoader {
 public:
  bool load_colour(const std::string& path, ColourImage& out, std::string& err) override;
  bool load_depth(const std::string& path, DepthImage& out, std::string& err) override;
};

/// Checks every image of the dataset up front (exists, decodes, size matches
/// the camera), reporting "path: ...; frame N will be skipped" warnings.
/// Returns the number of frames with a bad image. Slow (decodes everything):
/// for `objslam check`-style validation, not needed before a replay.
std::size_t check_dataset_images(const Dataset& ds, ImageLoader& loader, Diagnostics& diag);

}  // namespace objslam::sim
