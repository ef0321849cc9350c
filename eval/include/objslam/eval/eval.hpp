#pragma once
// Evaluation of a run against a dataset's ground truth (paper §IV metrics).
// The formats and every decision (gate, label compatibility, when the map is
// aligned, what "size error" means) are documented in docs/EVAL.md.
//
//   run OUT/      map.csv, trajectory.txt (TUM), [summary.json], [map_history.csv]
//   dataset DIR/  objects.csv, groundtruth.txt (TUM)
//
// The library API (evaluate(), ate_rmse(), the readers) is what `objslam eval`
// and the benchmark programs call; nothing here prints.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/io/ate.hpp"
#include "objslam/io/diag.hpp"
#include "objslam/io/map_csv.hpp"
#include "objslam/io/tum.hpp"  // TimedPose, read_tum_trajectory, associate
#include "objslam/sim/objects.hpp"

namespace objslam::eval {

// eval/ is written against io/ (Diagnostics, EstObject, AteStats, ...) as sim/
// is (objslam/sim/io_names.hpp), and reads the dataset's ground truth with
// sim/io's objects.csv reader.
using namespace objslam::io;
using sim::ObjectRow;

// ---------------------------------------------------------------------------
// Data read from the files
// ---------------------------------------------------------------------------

// EstObject (a row of map.csv / map_history.csv): io/map_csv.hpp.

/// One ground-truth object (objects.csv as read by sim/io's
/// read_objects_csv, with the rotation as a matrix).
struct GtObject {
  long instance = -1;
  std::string label;
  Vec3 c = Vec3::Zero();       ///< centre (world)
  Vec3 d = Vec3::Ones();       ///< FULL extents (m), > 0
  Mat3 R = Mat3::Identity();   ///< world <- box
};
GtObject to_gt_object(const ObjectRow& row);

/// read_map_csv, read_map_history_csv: io/map_csv.hpp.
/// objects.csv through sim/io's reader, converted.
bool read_gt_objects(const std::string& path, std::vector<GtObject>& out, Diagnostics& diag);
/// Trajectories are read with io's read_tum_trajectory (io/tum.hpp).

// Trajectory error: io/ate.hpp (horn_align, AteStats, ate, ate_rmse).

// ---------------------------------------------------------------------------
// Object matching
// ---------------------------------------------------------------------------

enum class LabelCompat { kExact, kSimilar };

/// Labels are compared after normalisation (lower case, '_' and '-' as
/// spaces, runs of spaces collapsed, trimmed). kSimilar also accepts labels
/// of one synonym group (docs/EVAL.md lists them, e.g. cabinet ~ suitcase).
std::string normalize_label(const std::string& s);
bool labels_compatible(const std::string& a, const std::string& b, LabelCompat mode);

/// Minimum-cost assignment of a rows x cols cost matrix (row-major, any
/// shape), O(n^3). allowed[i*cols+j] == false forbids a pair. The result has
/// the maximum number of allowed pairs and, among those, the least total
/// cost. Returns row -> col (or -1).
std::vector<int> hungarian_assign(const std::vector<double>& cost, const std::vector<char>& allowed,
                                  std::size_t rows, std::size_t cols);

/// Exact IoU of the oriented box of an estimated object (half-extents a)
/// with a ground-truth box (full extents d).
double object_iou(const EstObject& e, const GtObject& g);
/// |sort(2a) - sort(d)|_2 (m).
double size_error(const EstObject& e, const GtObject& g);

/// e moved by T (frame change): c <- T c, R <- T.R R.
EstObject transformed(const EstObject& e, const Pose& T);

// ---------------------------------------------------------------------------
// Whole evaluation
// ---------------------------------------------------------------------------

enum class AlignMap {
  kAuto,  ///< no when OUT/summary.json's "frame" (or "trajectory_frame") is
          ///< "groundtruth"/"gt"; else yes iff the alignment lowers the ATE by
          ///< more than EvalOptions::align_threshold_m (docs/EVAL.md)
  kYes,   ///< always move the map by the ATE alignment
  kNo,    ///< never
};

struct EvalOptions {
  double gate_m = 1.0;                    ///< max centroid distance of a match
  LabelCompat label_compat = LabelCompat::kExact;
  AlignMap align_map = AlignMap::kAuto;
  double max_dt = 0.02;                   ///< timestamp association (s)
  double align_threshold_m = 0.05;        ///< kAuto: align iff rmse_unaligned > rmse + this
  int curve_objects = 5;                  ///< IoU-over-time curves for this many TPs (<= 0: all)
};

struct ObjectMatch {
  long est_id = -1;
  std::string est_label;
  long est_instance = -1;   ///< map.csv's optional instance column
  long observations = 0;
  long gt_instance = -1;
  std::string gt_label;
  double centroid_dist_m = 0;
  double iou3d = 0;
  double size_err_m = 0;
};

/// 1 - IoU over time for one matched object (from map_history.csv).
struct IouCurve {
  long est_id = -1;
  long gt_instance = -1;
  std::string label;
  long observations = 0;     ///< in the final map
  std::vector<double> dt_s;  ///< seconds since the object's first snapshot
  std::vector<double> iou_err;
};

/// Does the map improve as it sees more? The paper's Fig. (IoU error over
/// time) for the kTrendObjects TPs with the most observations: the mean 1 - IoU
/// of their snapshots in the first second after each was first seen, and the
/// mean of each one's last snapshot (issue 12 asks last <= 0.7x first).
struct IouTrend {
  static constexpr int kTrendObjects = 10;
  bool valid = false;  ///< false: no map_history.csv or no TP with a snapshot
  int objects = 0;
  double first_second = 0, last = 0;
  double ratio() const { return first_second > 0 ? last / first_second : 0.0; }
};

struct EvalResult {
  bool ok = false;  ///< inputs read without errors (see the Diagnostics)
  std::size_t tp = 0, fp = 0, fn = 0;
  double precision = 0, recall = 0;  ///< 0 when undefined
  /// Means over TPs; 0 (JSON null) when tp == 0.
  double iou3d_mean = 0, centroid_err_mean_m = 0, size_err_mean_m = 0;
  AteStats ate;                      ///< ate.valid false: JSON null
  bool map_aligned = false;          ///< the map was moved by ate.alignment
  /// False when the dataset has no objects.csv (a real sequence, a bag's
  /// run folder): only the trajectory is evaluated, TP/FP/FN stay 0.
  bool objects_evaluated = false;
  std::vector<ObjectMatch> matches;  ///< TPs, by est id
  std::vector<long> fp_ids;          ///< unmatched estimated ids
  std::vector<long> fn_instances;    ///< unmatched ground-truth instances
  std::vector<IouCurve> curves;      ///< empty without map_history.csv
  IouTrend iou_trend;                ///< from the curves of the most observed TPs
};

/// Objects only: match est to gt and fill tp/fp/fn, matches, means.
void evaluate_objects(const std::vector<EstObject>& est, const std::vector<GtObject>& gt, const EvalOptions& opt,
                      EvalResult* r);

/// Reads everything, computes every metric. Problems go to diag (file:line).
EvalResult evaluate(const std::string& run_dir, const std::string& dataset_dir, const EvalOptions& opt,
                    Diagnostics& diag);

/// JSON text (keys tp, fp, fn, precision, recall, iou3d_mean,
/// centroid_err_mean_m, size_err_mean_m, ate_rmse_m, ..., objects[], curves[]).
std::string eval_json(const EvalResult& r);
/// CSV `id,gt_instance,label,dt_s,iou,iou_err` of every curve.
std::string curves_csv(const EvalResult& r);

}  // namespace objslam::eval
