#pragma once
// Synthetic RGB-D scenes with ground truth (the `objslam synth` generator).
//
// A Scene is a room (floor, four walls, ceiling: planes) holding objects
// (ellipsoids or boxes) of COCO classes, a camera trajectory T_w_c (world z
// up, camera looks along +z, x right, y down) and the noise models of the
// simulated sensors. render() ray-casts one frame (colour, depth, instance
// mask); detect() turns the instance mask into 2-D detections with a
// detector error model; write_dataset() writes the TUM RGB-D layout described
// in docs/FORMATS.md and docs/SYNTH.md.
//
// Determinism: all randomness comes from one std::mt19937_64 per purpose,
// seeded from the scene seed; uniform and normal variates are computed here
// from the raw 64-bit output (never std::*_distribution, whose algorithms are
// implementation-defined), and sin/cos are our own polynomials (libm may
// differ in the last bit between x86-64 and aarch64). Only + - * / and sqrt
// (correctly rounded by IEEE 754) touch generated values, so a seed gives the
// same bytes on every machine built with -ffp-contract=off.
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/core/types.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/io/tum.hpp"
#include "objslam/io/writers.hpp"
#include "objslam/sim/io_names.hpp"

namespace objslam::sim::synth {

// ---------------------------------------------------------------------------
// Deterministic numerics
// ---------------------------------------------------------------------------
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : e_(seed) {}
  std::uint64_t raw() { return e_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(e_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Integer in [0, n) (n > 0).
  int below(int n) { return static_cast<int>(e_() % static_cast<std::uint64_t>(n)); }
  bool chance(double p) { return uniform() < p; }
  /// Standard normal: Marsaglia's polar method with our own log (det_log).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::mt19937_64 e_;
  bool have_spare_ = false;
  double spare_ = 0;
};

/// Seed of an independent random stream (splitmix64 of seed and stream id).
/// Streams: 1 layout, 2 trajectory, 3 odometry, 4 accelerometer,
/// 5 detector, 6 drift noise (synth drift), 100 + i depth noise of frame i.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream);

/// Bit-reproducible sin/cos/log (range reduction + polynomials, no libm).
double det_sin(double x);
double det_cos(double x);
double det_log(double x);  ///< natural log, x > 0
/// Rotation about world z (yaw), and a general axis-angle via det_sin/det_cos.
Mat3 det_rot_z(double yaw);
Mat3 det_exp(const Vec3& phi);
/// Unit quaternion (qw, qx, qy, qz) with qw >= 0 from a rotation matrix.
Vec4 quat_wxyz(const Mat3& R);

// ---------------------------------------------------------------------------
// Classes, objects, scenes
// ---------------------------------------------------------------------------
enum class Shape : std::uint8_t { kEllipsoid, kBox };
enum class PoseMode : std::uint8_t { kUpright, kLying, kArbitrary };

/// Class size prior used for generation (FULL extents, metres: length along
/// the object's x, width along y, height along z = up when upright).
struct ClassInfo {
  std::string label;
  double length = 0, width = 0, height = 0;
  int orientation = 0;   ///< as the priors table: 0 vertical, 1 horizontal, 2 uncertain
  bool on_desk = false;  ///< placed on desks (else on the floor)
};
/// The generator's class table: priors.hpp's table when present, else a
/// local table of ~16 COCO classes (see synth_scene.cpp).
const std::vector<ClassInfo>& class_table();
const ClassInfo* find_class(const std::string& label);
/// Classes a detector confuses `label` with (may be empty).
std::vector<std::string> confusable(const std::string& label);

struct Object {
  int instance = 0;
  std::string label;
  Shape shape = Shape::kEllipsoid;
  Mat3 R = Mat3::Identity();  ///< world <- object
  Vec3 c = Vec3::Zero();      ///< centre (world)
  Vec3 half = Vec3::Ones();   ///< semi-axes (ellipsoid) / half extents (box)
  Vec3 colour = Vec3(0.5, 0.5, 0.5);  ///< base albedo RGB in [0,1]
  double tex_scale = 0.03;    ///< texture cell size (metres)
  std::uint32_t tex_seed = 1;
  /// Planned around but not placed: a random object the camera would pass
  /// through. scene.txt keeps it (`dropped=1`) because the trajectory was
  /// planned with it (its look-at targets and centre), so that the file
  /// regenerates the same trajectory.
  bool dropped = false;
};

enum class TrajectoryKind : std::uint8_t { kWalk, kOrbit, kTum };

/// Everything that defines a scene before randomisation: named scenes and
/// .scene files both produce one of these (see docs/SYNTH.md for the keys).
struct SceneSpec {
  std::string name = "office";
  int frames = 300;
  double fps = 30.0;
  double t0 = 1000.0;  ///< timestamp of frame 0 (seconds)
  int width = 640, height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;  ///< scaled to width/height if not set
  bool intrinsics_set = false;
  double depth_scale = 5000.0;
  Vec3 room = Vec3(6.0, 5.0, 2.8);  ///< room size x, y, height (metres)
  int desks = 1;
  int desk_objects = 9;    ///< objects on desks (total)
  int floor_objects = 6;   ///< furniture/objects on the floor
  std::vector<std::string> desk_classes;   ///< empty: defaults
  std::vector<std::string> floor_classes;  ///< empty: defaults
  double size_jitter = 0.25;  ///< sizes drawn in prior * [1 - j, 1 + j]
  double box_fraction = 0.0;  ///< fraction of (non-desk) objects rendered as boxes
  bool desks_as_boxes = true; ///< support surfaces are boxes (objects rest on them)
  // trajectory
  TrajectoryKind trajectory = TrajectoryKind::kWalk;
  std::string tum_path;       ///< kTum: groundtruth.txt to replay
  double speed = 0.35;        ///< m/s along the path (walk); orbit: tangential
  double shake = 0.004;       ///< hand shake amplitude (m; radians ~ x2)
  double orbit_radius = 1.6, orbit_height = 1.3;
  double orbit_sweep = 6.283185307179586;  ///< radians covered by the orbit
  double look_dwell = 3.0;    ///< seconds per look-at target (walk)
  // sensors
  double depth_noise = 0.0015;   ///< sigma (m) at 1 m, grows with z^2; 0 = exact
  double depth_min = 0.3, depth_max = 10.0;
  double odo_trans_noise = 0.02; ///< relative sigma of odometry translation
  double odo_rot_noise = 0.02;   ///< relative sigma of rotation (+ floor below)
  double odo_floor_trans = 0.0005, odo_floor_rot = 0.0005;  ///< m, rad per frame
  double odo_yaw_bias = 0.002;   ///< rad per metre travelled (constant drift)
  double accel_noise = 0.05;     ///< m/s^2 per axis
  // detector
  double det_pixel_noise = 1.5;  ///< px at 640 wide (scaled with width)
  double det_rel_noise = 0.02;   ///< extra sigma as a fraction of box size
  double det_miss = 0.04;        ///< base miss probability
  double det_miss_occluded = 0.6;///< added at full occlusion
  double det_min_pixels = 60;    ///< at 640x480 (scaled with area)
  double det_confusion = 0.04;   ///< label swap probability (related classes)
  double det_false_positive = 0.08;  ///< expected false positives per frame
  /// Objects given explicitly (`object` lines of a .scene file); placed as is.
  std::vector<Object> fixed_objects;
  bool random_objects = true;  ///< false: only fixed_objects
};

/// Named scenes: office (default), fr1-like, fr2-like, fr3-like, 3rscan-like, tiny.
std::vector<std::string> scene_names();
bool named_scene(const std::string& name, SceneSpec* out);
/// Parse a .scene file (key = value lines, `object ...` lines; see docs/SYNTH.md).
/// Problems are reported as "file:line: message"; returns false on errors.
bool parse_scene_file(const std::string& path, SceneSpec* out, Diagnostics& diag);
/// Apply one `key = value` setting (also used by the command line).
bool apply_setting(SceneSpec* spec, const std::string& key, const std::string& value, std::string* err);

struct Scene {
  SceneSpec spec;
  std::uint64_t seed = 0;
  Intrinsics K;
  std::vector<Object> objects;
  /// The objects the trajectory was planned around, in that order: `objects`
  /// plus the dropped ones (Object::dropped); what scene.txt lists.
  std::vector<Object> planned;
  std::vector<double> stamps;  ///< seconds, strictly increasing
  std::vector<Pose> gt;        ///< T_w_c per frame
  std::vector<Pose> odometry;  ///< drifting T_w_c per frame
  std::vector<Vec3> accel;     ///< specific force in the camera frame
};

/// Lay out objects, generate the trajectory and the odometry/IMU streams.
bool build_scene(const SceneSpec& spec, std::uint64_t seed, Scene* out, Diagnostics& diag);

// ---------------------------------------------------------------------------
// Rendering and detection
// ---------------------------------------------------------------------------
struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;      ///< RGB interleaved, row-major
  std::vector<double> depth;          ///< z-depth (metres), 0 = no surface
  std::vector<std::int16_t> instance; ///< object index in Scene::objects, -1 = room
  /// Per object: pixels where the object is the nearest surface, and pixels
  /// its silhouette covers in the image regardless of occlusion.
  std::vector<int> visible_pixels, silhouette_pixels;
  /// Per object: extent of its visible pixels (umin, vmin, umax, vmax), or
  /// (w, h, -1, -1) when none is visible.
  std::vector<std::array<int, 4>> visible_rect;
};

/// Ray-cast one view of the scene (exact geometry; no sensor noise). shade =
/// false skips the colour image (depth, mask and counts only).
void render(const Scene& scene, const Pose& T_w_c, Frame* out, bool shade = true);

/// Ray/surface distance along camera ray through pixel (u, v) to one object
/// (z-depth; <= 0 when missed). Exposed for tests.
double object_depth(const Object& o, const Pose& T_w_c, const Intrinsics& K, double u, double v);

/// Tight projected box of the object's silhouette if nothing occluded it and
/// the image were unbounded (from the projected quadric for ellipsoids, the
/// 8 corners for boxes). Returns false when the object is not fully in front.
bool projected_box(const Object& o, const Pose& T_w_c, const Intrinsics& K, Box* box);

struct SynthDetection {
  std::string label;
  double score = 0;
  Box box = Box::Zero();
  int instance = -1;
};

/// Detections of one rendered frame: the visible-pixel extent of each object,
/// with noise, misses, confusion and false positives drawn from rng.
std::vector<SynthDetection> detect(const Scene& scene, const Frame& frame, Rng* rng);
/// The same without any noise/miss/false positive (exact visible extents of
/// every object with at least one visible pixel). Image coordinates have
/// pixel centres at integers (as K): pixel u spans [u - 0.5, u + 0.5], so a
/// box of visible pixels umin..umax is [umin - 0.5, umax + 0.5].
std::vector<SynthDetection> detect_exact(const Scene& scene, const Frame& frame);

// ---------------------------------------------------------------------------
// Writing a dataset
// ---------------------------------------------------------------------------
struct WriteOptions {
  bool images = true;
  bool depth_pgm = false;  ///< depth/<t>.pgm (16-bit big-endian) instead of PNG
};
/// Write the dataset folder (created if needed). Returns false and reports
/// via diag on I/O errors.
bool write_dataset(const Scene& scene, const std::string& dir, const WriteOptions& opt, Diagnostics& diag);

/// "%.6f" timestamp used in file names and text files.
std::string stamp_str(double t);
/// The scene as a .scene file (all settings, every object fixed,
/// random_objects = false): parse_scene_file + build_scene with the same seed
/// reproduce the dataset. Written as scene.txt.
std::string scene_text(const Scene& scene);
/// Raw 16-bit depth image of a frame (units of 1/depth_scale metres, 0 =
/// invalid) with the depth noise model of the scene (stream 100 + frame).
std::vector<std::uint16_t> depth_raw(const Scene& scene, const Frame& frame, std::size_t frame_index);

// ---------------------------------------------------------------------------
// Drifting odometry from a trajectory (`objslam synth drift`, sim/synth/drift.cpp)
// ---------------------------------------------------------------------------
/// Per step i (rows i-1 -> i of the input, in file order, gaps included):
///   dT = G_{i-1}^-1 G_i = (dR, dt),  d = |dt|,  u = R_{G,i-1}^T e_z (world up)
///   D.t = (1 + scale) dt + n_t,            n_t ~ N(0, (noise_trans d)^2 I)
///   D.R = exp(yaw_per_m d u) dR exp(n_r),  n_r ~ N(0, (noise_rot d)^2 I)
///   O_0 = G_0,  O_i = O_{i-1} D  (rotation re-orthonormalised).
/// Without noise the heading error after a path of length L is yaw_per_m L
/// about world z and every step's length is (1 + scale) d (docs/SYNTH.md).
struct DriftOptions {
  double scale = 0.02;          ///< relative translation error of every step
  double yaw_per_m = 0.02;      ///< rad of extra yaw about world up per metre travelled
  double noise_trans = 0.005;   ///< per axis, as a fraction of the step length d
  double noise_rot = 0.005;     ///< rad per metre of the step, per axis
  std::uint64_t seed = 1;       ///< noise stream 6 of this seed
  bool skip_bad_lines = false;  ///< malformed input lines: warnings (skipped) instead of errors
};

/// The drifting trajectory of `gt` (same timestamps, same order).
std::vector<TrajectoryRow> drift_trajectory(const std::vector<TimedPose>& gt, const DriftOptions& opt);

/// Statistics of a drift_file call (for the summary line).
struct DriftSummary {
  std::size_t poses = 0;
  double path_m = 0;        ///< ground-truth path length (sum of step lengths)
  double end_error_m = 0;   ///< |O_N.t - G_N.t| of the last pose
};

/// Reads a TUM trajectory (`in`), writes its drifting odometry as TUM
/// (`out`, atomically). Malformed lines are errors "in:line: ..." (or, with
/// skip_bad_lines, warnings and skipped); a duplicated or out-of-order
/// timestamp is a warning (the row is skipped, as the TUM reader does for
/// every consumer); an empty trajectory is an error.
bool drift_file(const std::string& in, const std::string& out, const DriftOptions& opt, Diagnostics& diag,
                DriftSummary* summary = nullptr);

}  // namespace objslam::sim::synth
