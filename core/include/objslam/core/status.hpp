#pragma once
// Status codes returned by the core instead of exceptions (the core is built
// with -fno-exceptions). Every function that can fail returns one of these,
// or a struct carrying one; outputs are left untouched or set finite on error.
#include <cstdint>

namespace objslam {

enum class Status : std::uint8_t {
  kOk = 0,
  kBehindCamera,      ///< quadric (partly) behind the image plane
  kCameraInside,      ///< camera centre inside (or on) the quadric
  kNotEllipse,        ///< projected conic is not a real ellipse
  kOutsideImage,      ///< predicted box entirely outside the image
  kInvalidInput,      ///< NaN/Inf or out-of-range input (e.g. semi-axis <= 0)
  kCapacityExceeded,  ///< fixed capacity reached; the item was refused
  kNotFound,
  kIllConditioned,    ///< linear system (near) singular
  kNotConverged,
  kParseError,
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kBehindCamera: return "behind camera";
    case Status::kCameraInside: return "camera inside quadric";
    case Status::kNotEllipse: return "conic is not an ellipse";
    case Status::kOutsideImage: return "box outside image";
    case Status::kInvalidInput: return "invalid input";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kNotFound: return "not found";
    case Status::kIllConditioned: return "ill-conditioned";
    case Status::kNotConverged: return "not converged";
    case Status::kParseError: return "parse error";
  }
  return "unknown";
}

}  // namespace objslam
