#pragma once
// Report figures drawn with OpenCV (no Python): a top-down map (ground-truth
// boxes, estimated ellipsoids, trajectories, scale bar) and a line plot
// (several series, axes, ticks, legend, optional +-std band). The header has
// no OpenCV type; the PNGs are written with cv::imwrite.
#include <cstdint>
#include <string>
#include <vector>

#include "objslam/core/geometry/se3.hpp"
#include "objslam/eval/eval.hpp"

namespace objslam::eval {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};
/// A fixed, colour-blind-friendly cycle (Okabe-Ito), index modulo its size.
Rgb palette(std::size_t i);

/// Ground-truth box: pose world <- box, half-extents.
struct PlotBox {
  Pose T;
  Vec3 half = Vec3::Ones();
  std::string label;
};
/// Estimated ellipsoid: pose world <- quadric, semi-axes. Drawn as its
/// orthographic shadow on the x-y plane, the ellipse of the 2x2 marginal
/// (R diag(a^2) R^T)_xy.
struct PlotEllipsoid {
  Pose T;
  Vec3 semi_axes = Vec3::Ones();
  std::string label;
  bool box = false;  ///< a box-shaped estimate: drawn as its outline, semi_axes its half-extents
};
struct PlotPolyline {
  std::vector<Vec3> xyz;  ///< only x, y are drawn
  std::string name;
  bool has_color = false;  ///< else palette(index)
  Rgb color;
};

/// World x to the right, world y up, equal scale on both axes.
struct TopDownMap {
  std::string title;
  std::vector<PlotBox> boxes;
  std::vector<PlotEllipsoid> ellipsoids;
  std::vector<PlotPolyline> trajectories;
  int width = 1000, height = 800;
  double margin_m = 0.3;  ///< around everything drawn
  /// Fixed world extent (x0, x1, y0, y1) instead of "everything drawn";
  /// ellipses and boxes centred outside it are left out (counted in
  /// write_top_down_png's *left_out), lines are clipped to the plot.
  bool fixed_view = false;
  double view_x0 = 0, view_x1 = 1, view_y0 = 0, view_y1 = 1;
  double label_scale = 0.4;         ///< font scale of the ellipse labels
  bool avoid_label_overlap = true;  ///< move ellipse labels off each other (leader line when moved)
};
/// False (and an error naming path in diag) when the size is unusable or the
/// PNG cannot be written.
bool write_top_down_png(const std::string& path, const TopDownMap& map, Diagnostics& diag,
                        std::size_t* left_out = nullptr);

/// Convenience: boxes from objects.csv, ellipsoids from map.csv rows,
/// labelled "label#id" (label_ids) or just the class name.
TopDownMap make_top_down(const std::vector<GtObject>& gt, const std::vector<EstObject>& est, bool label_ids = true);

struct Series {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> band;  ///< empty, or one half-width (e.g. std) per point: y +- band shaded
  bool has_color = false;    ///< else palette(index)
  Rgb color;
};
struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 900, height = 600;
  bool y_include_zero = false;  ///< extend the y range to contain 0
};
/// Non-finite points are skipped. False (and an error naming path in diag) on
/// an unusable size or a failed write.
bool write_line_plot_png(const std::string& path, const LinePlot& plot, Diagnostics& diag);

/// Mean and std of several curves on the grid 0, step, 2 step, ...: each curve
/// holds its last value between snapshots and counts up to its last time;
/// grid points covered by no curve are left out. Name "mean +- std".
Series mean_std_series(const std::vector<IouCurve>& curves, double step);

/// The IoU-error figure: one series per curve (label#id) and, when there are
/// at least two curves, their mean with a +-std band.
LinePlot iou_error_plot(const EvalResult& r, double step = 0.5);

/// "Nice" axis ticks (1, 2, 5 x 10^k) covering [lo, hi], about n of them.
std::vector<double> nice_ticks(double lo, double hi, int n);

}  // namespace objslam::eval
