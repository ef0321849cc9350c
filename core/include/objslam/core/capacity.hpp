#pragma once
// Compile-time capacities of the core: every buffer of the core is sized here
// and allocated once (as members of the objects that own them) at
// initialisation. Exceeding a capacity is a reported, recoverable condition
// (observation refused or oldest/weakest landmark pruned, with a counter),
// never an allocation.
//
// Two profiles: the desktop default, and a small firmware profile selected by
// -DOBJSLAM_PROFILE=firmware in CMake (defines OBJSLAM_PROFILE_FIRMWARE).
// Each value may also be overridden one by one with -DOBJSLAM_CAP_<NAME>=N.
#include <cstddef>

namespace objslam::cap {

#if defined(OBJSLAM_PROFILE_FIRMWARE)
#define OBJSLAM_CAP_DEFAULT(desktop, firmware) (firmware)
#else
#define OBJSLAM_CAP_DEFAULT(desktop, firmware) (desktop)
#endif

#ifndef OBJSLAM_CAP_LANDMARKS
#define OBJSLAM_CAP_LANDMARKS OBJSLAM_CAP_DEFAULT(128, 48)
#endif
#ifndef OBJSLAM_CAP_DETECTIONS
#define OBJSLAM_CAP_DETECTIONS OBJSLAM_CAP_DEFAULT(64, 24)
#endif
#ifndef OBJSLAM_CAP_WINDOW
#define OBJSLAM_CAP_WINDOW OBJSLAM_CAP_DEFAULT(16, 8)
#endif
#ifndef OBJSLAM_CAP_BATCH_KEYFRAMES
#define OBJSLAM_CAP_BATCH_KEYFRAMES OBJSLAM_CAP_DEFAULT(256, 32)
#endif
#ifndef OBJSLAM_CAP_TRACKS
#define OBJSLAM_CAP_TRACKS OBJSLAM_CAP_DEFAULT(96, 32)
#endif
#ifndef OBJSLAM_CAP_PRIOR_CLASSES
#define OBJSLAM_CAP_PRIOR_CLASSES OBJSLAM_CAP_DEFAULT(512, 256)
#endif

/// Landmarks (quadrics) in the map.
inline constexpr std::size_t kMaxLandmarks = OBJSLAM_CAP_LANDMARKS;
/// Detections accepted per frame (more are refused and counted).
inline constexpr std::size_t kMaxDetections = OBJSLAM_CAP_DETECTIONS;
/// Keyframes in the online (sliding-window) solve.
inline constexpr std::size_t kWindowKeyframes = OBJSLAM_CAP_WINDOW;
/// Keyframes in one batch solve.
inline constexpr std::size_t kBatchKeyframes = OBJSLAM_CAP_BATCH_KEYFRAMES;
/// Short-term (SORT) box tracks alive at once.
inline constexpr std::size_t kMaxTracks = OBJSLAM_CAP_TRACKS;
/// Classes in a priors table.
inline constexpr std::size_t kMaxPriorClasses = OBJSLAM_CAP_PRIOR_CLASSES;
/// Longest class label (bytes, including the terminating zero).
inline constexpr std::size_t kLabelBytes = 48;

}  // namespace objslam::cap

// Solver storage (appended by the solver; see docs/SOLVER.md).
namespace objslam::cap {
/// Box observations stored per keyframe (more are refused and counted).
inline constexpr std::size_t kMaxObsPerKeyframe = kMaxDetections;
/// Box observations of one landmark in one solve: at most one per keyframe,
/// so at most one per keyframe of the largest (batch) problem.
inline constexpr std::size_t kMaxObsPerLandmark = kBatchKeyframes;
/// Box observations per landmark kept at the fixed poses of keyframes that
/// left the online window (SolverParams::fixed_observations).
inline constexpr std::size_t kFixedObsPerLandmark = OBJSLAM_CAP_DEFAULT(8, 4);
/// Ill-conditioned landmark ids listed in one SolveReport (more are counted).
inline constexpr std::size_t kMaxReportedIds = 16;
/// Accepted-step costs kept in one SolveReport.
inline constexpr std::size_t kMaxCostHistory = 64;
}  // namespace objslam::cap
