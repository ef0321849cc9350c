// OpenCV drawing of the report figures (see plot.hpp).
#include "objslam/eval/plot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace objslam::eval {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }
const cv::Scalar kBlack(0, 0, 0), kGrey(150, 150, 150), kLightGrey(225, 225, 225), kWhite(255, 255, 255);
const cv::Scalar kBoxColour(60, 140, 40);      // ground truth: green
const cv::Scalar kEllipseColour(40, 40, 210);  // estimates: red

std::string fmt_tick(double v, double step) {
  char b[32];
  const int decimals = step >= 1.0 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::fabs(v) < step * 1e-6) v = 0.0;  // no "-0"
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale, const cv::Scalar& c, int thick = 1) {
  cv::putText(img, s, p, kFont, scale, c, thick, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale, int thick = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thick, &base);
}

bool check_size(const std::string& path, int w, int h, Diagnostics& diag) {
  if (w >= 200 && h >= 150 && w <= 10000 && h <= 10000) return true;
  diag.error(path, 0, "image size must be within 200x150 .. 10000x10000");
  return false;
}

bool save(const std::string& path, const cv::Mat& img, Diagnostics& diag) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    diag.error(path, 0, e.what());
    return false;
  }
  if (!ok) diag.error(path, 0, "cannot write PNG");
  return ok;
}

/// Ellipse points of the x-y marginal of R diag(a^2) R^T around c.
std::vector<Eigen::Vector2d> ellipse_xy(const PlotEllipsoid& e, int n = 72) {
  const Mat3 M = e.T.R * e.semi_axes.cwiseAbs2().asDiagonal() * e.T.R.transpose();
  const Eigen::Matrix2d M2 = M.topLeftCorner<2, 2>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M2);
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::Matrix2d L = es.eigenvectors() * ev.asDiagonal();
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(n);
    pts.push_back(e.T.t.head<2>() + L * Eigen::Vector2d(std::cos(th), std::sin(th)));
  }
  return pts;
}

std::vector<Eigen::Vector2d> box_corners_xy(const PlotBox& b) {
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 8; ++k) {
    const Vec3 s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
    pts.push_back((b.T * s.cwiseProduct(b.half)).head<2>());
  }
  return pts;
}

/// Interpolation-free world -> pixel map with equal scale.
struct View {
  double xmin = 0, ymax = 0, s = 1;
  int x0 = 0, y0 = 0;
  cv::Point2f px(const Eigen::Vector2d& p) const {
    return cv::Point2f(static_cast<float>(x0 + (p.x() - xmin) * s), static_cast<float>(y0 + (ymax - p.y()) * s));
  }
};

std::vector<cv::Point> to_px(const View& v, const std::vector<Eigen::Vector2d>& pts) {
  std::vector<cv::Point> o;
  for (const auto& p : pts) {
    const cv::Point2f f = v.px(p);
    o.emplace_back(cvRound(f.x * 16.0f), cvRound(f.y * 16.0f));  // 4 fractional bits for LINE_AA
  }
  return o;
}

void polyline(cv::Mat& img, const std::vector<cv::Point>& p16, bool closed, const cv::Scalar& c, int thick) {
  if (p16.empty()) return;
  const cv::Point* pts = p16.data();
  const int n = static_cast<int>(p16.size());
  cv::polylines(img, &pts, &n, 1, closed, c, thick, cv::LINE_AA, 4);
}

double nice_step(double range, int n) {
  const double raw = range / std::max(1, n);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * p;
}

cv::Scalar series_colour(const Series& s, std::size_t i) { return bgr(s.has_color ? s.color : palette(i)); }

}  // namespace

Rgb palette(std::size_t i) {
  static const Rgb c[] = {{0, 114, 178}, {213, 94, 0},   {0, 158, 115}, {204, 121, 167},
                          {230, 159, 0}, {86, 180, 233}, {0, 0, 0},     {240, 228, 66}};
  return c[i % (sizeof c / sizeof c[0])];
}

std::vector<double> nice_ticks(double lo, double hi, int n) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return t;
  const double step = nice_step(hi - lo, n);
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) t.push_back(v);
  return t;
}

TopDownMap make_top_down(const std::vector<GtObject>& gt, const std::vector<EstObject>& est, bool label_ids) {
  TopDownMap m;
  for (const auto& g : gt) m.boxes.push_back({Pose{g.R, g.c}, 0.5 * g.d, g.label});
  // A landmark its views do not determine (map.csv constrained = 0) is
  // labelled with a "?": its place is the size prior's guess.
  for (const auto& e : est)
    m.ellipsoids.push_back({Pose{e.R, e.c}, e.a,
                            (label_ids ? e.label + "#" + std::to_string(e.id) : e.label) + (e.constrained == 0 ? "?" : ""),
                            e.box});
  return m;
}

namespace {

/// The part of a map that a fixed view shows: what is centred outside it is
/// left out (counted in *left_out).
TopDownMap visible_part(const TopDownMap& map_in, std::size_t* left_out) {
  TopDownMap map = map_in;
  if (left_out) *left_out = 0;
  if (!map.fixed_view) return map;
  auto inside = [&](const Vec3& c) {
    return c.x() >= map.view_x0 && c.x() <= map.view_x1 && c.y() >= map.view_y0 && c.y() <= map.view_y1;
  };
  std::vector<PlotBox> b;
  std::vector<PlotEllipsoid> e;
  std::size_t n_out = 0;
  for (const auto& x : map_in.boxes) {
    if (inside(x.T.t)) b.push_back(x);
    else ++n_out;
  }
  for (const auto& x : map_in.ellipsoids) {
    if (inside(x.T.t)) e.push_back(x);
    else ++n_out;
  }
  if (left_out) *left_out = n_out;
  map.boxes = b;
  map.ellipsoids = e;
  return map;
}

/// Everything to draw of a top-down map, in world x-y.
struct TopDownShapes {
  std::vector<std::vector<Eigen::Vector2d>> boxes, ells, trajs;
};

TopDownShapes shapes_xy(const TopDownMap& map) {
  TopDownShapes sh;
  for (const auto& b : map.boxes) sh.boxes.push_back(box_corners_xy(b));
  // A box-shaped estimate: its 8 corners, drawn as their hull like a truth box.
  for (const auto& e : map.ellipsoids)
    sh.ells.push_back(e.box ? box_corners_xy(PlotBox{e.T, e.semi_axes, e.label}) : ellipse_xy(e));
  for (const auto& t : map.trajectories) {
    std::vector<Eigen::Vector2d> p;
    for (const auto& q : t.xyz)
      if (q.allFinite()) p.push_back(q.head<2>());
    sh.trajs.push_back(p);
  }
  return sh;
}

/// Where the plot area lies in the image and which part of the world it shows.
struct TopDownLayout {
  int left = 0, top = 0, pw = 0, ph = 0;
  View v;
  double wxmax = 0, wymin = 0;  ///< the world's right and bottom edges of the plot area
  cv::Rect area;
};

/// Equal-scale view of the shapes' bounding box plus the margin (or the fixed
/// view), centred in the plot area.
TopDownLayout fit_layout(const TopDownMap& map, const TopDownShapes& sh) {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const auto* set : {&sh.boxes, &sh.ells, &sh.trajs})
    for (const auto& v : *set)
      for (const auto& p : v) {
        if (!p.allFinite()) continue;
        xmin = std::min(xmin, p.x());
        xmax = std::max(xmax, p.x());
        ymin = std::min(ymin, p.y());
        ymax = std::max(ymax, p.y());
      }
  if (!(xmax >= xmin)) xmin = ymin = -1.0, xmax = ymax = 1.0;
  xmin -= map.margin_m, xmax += map.margin_m, ymin -= map.margin_m, ymax += map.margin_m;
  if (map.fixed_view) xmin = map.view_x0, xmax = map.view_x1, ymin = map.view_y0, ymax = map.view_y1;
  if (xmax - xmin < 1e-3) xmin -= 0.5, xmax += 0.5;
  if (ymax - ymin < 1e-3) ymin -= 0.5, ymax += 0.5;

  TopDownLayout L;
  const int right = 15, bottom = 40;
  L.left = 55;
  L.top = map.title.empty() ? 15 : 40;
  L.pw = map.width - L.left - right;
  L.ph = map.height - L.top - bottom;
  View& v = L.v;
  v.s = std::min(L.pw / (xmax - xmin), L.ph / (ymax - ymin));
  // Centre the used area.
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  v.xmin = cx - 0.5 * L.pw / v.s;
  v.ymax = cy + 0.5 * L.ph / v.s;
  v.x0 = L.left;
  v.y0 = L.top;
  L.wxmax = v.xmin + L.pw / v.s;
  L.wymin = v.ymax - L.ph / v.s;
  L.area = cv::Rect(L.left, L.top, L.pw, L.ph);
  return L;
}

/// Grid and tick labels (metres), frame, axis names and title.
void draw_top_down_axes(cv::Mat& img, const TopDownLayout& L, const TopDownMap& map) {
  const int left = L.left, top = L.top, pw = L.pw, ph = L.ph;
  const View& v = L.v;
  for (double x : nice_ticks(v.xmin, L.wxmax, 8)) {
    const int px = cvRound(v.px({x, 0}).x);
    cv::line(img, {px, top}, {px, top + ph}, kLightGrey, 1);
    const std::string s = fmt_tick(x, nice_step(L.wxmax - v.xmin, 8));
    text(img, s, {px - text_size(s, 0.4).width / 2, top + ph + 16}, 0.4, kBlack);
  }
  for (double y : nice_ticks(L.wymin, v.ymax, 8)) {
    const int py = cvRound(v.px({0, y}).y);
    cv::line(img, {left, py}, {left + pw, py}, kLightGrey, 1);
    const std::string s = fmt_tick(y, nice_step(v.ymax - L.wymin, 8));
    text(img, s, {left - 6 - text_size(s, 0.4).width, py + 4}, 0.4, kBlack);
  }
  cv::rectangle(img, L.area, kGrey, 1);
  text(img, "x [m]", {left + pw - 40, top + ph + 32}, 0.45, kBlack);
  text(img, "y [m]", {4, top - 4 > 12 ? top - 4 : 12}, 0.45, kBlack);
  if (!map.title.empty()) text(img, map.title, {left, 26}, 0.6, kBlack, 1);
}

/// Trajectories, then boxes with their labels, then ellipses (estimates on top).
void draw_top_down_shapes(cv::Mat& img, const TopDownLayout& L, const TopDownMap& map, const TopDownShapes& sh) {
  const View& v = L.v;
  for (std::size_t i = 0; i < sh.trajs.size(); ++i) {
    const auto& t = map.trajectories[i];
    const cv::Scalar c = bgr(t.has_color ? t.color : palette(i));
    polyline(img, to_px(v, sh.trajs[i]), false, c, 2);
    if (!sh.trajs[i].empty()) cv::circle(img, v.px(sh.trajs[i].front()), 4, c, cv::FILLED, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < sh.boxes.size(); ++i) {
    std::vector<cv::Point> hull;
    cv::convexHull(to_px(v, sh.boxes[i]), hull);
    polyline(img, hull, true, kBoxColour, 2);
    const cv::Point2f c = v.px(map.boxes[i].T.t.head<2>());
    text(img, map.boxes[i].label, {cvRound(c.x) - text_size(map.boxes[i].label, 0.4).width / 2, cvRound(c.y) + 16},
         0.4, kBoxColour);
  }
  for (std::size_t i = 0; i < sh.ells.size(); ++i) {
    std::vector<cv::Point> p = to_px(v, sh.ells[i]);
    if (map.ellipsoids[i].box) {
      std::vector<cv::Point> hull;
      cv::convexHull(p, hull);
      p.swap(hull);
    }
    polyline(img, p, true, kEllipseColour, 2);
    const cv::Point2f c = v.px(map.ellipsoids[i].T.t.head<2>());
    cv::drawMarker(img, c, kEllipseColour, cv::MARKER_CROSS, 8, 1, cv::LINE_AA);
  }
}

/// The place of a w x h label for centre c: right of and above it, or with
/// map.avoid_label_overlap the candidate on rings around the centre, nearest
/// first, that overlaps the fewest labels placed before and stays in the plot.
/// *moved: not the classic spot (a leader line is drawn).
cv::Rect label_place(const TopDownLayout& L, const TopDownMap& map, const std::vector<cv::Rect>& placed,
                     cv::Point c, int w, int h, bool* moved) {
  cv::Rect best(c.x + 5, c.y - 5 - h + 3, w, h);  // the classic spot: right of and above the centre
  *moved = false;
  if (!map.avoid_label_overlap) return best;
  auto overlap = [&](const cv::Rect& r) {
    int a = 0;
    for (const auto& q : placed) a += (r & q).area();
    if (!L.area.contains(r.tl()) || !L.area.contains(r.br() - cv::Point(1, 1))) a += w * h;  // outside the plot
    return a;
  };
  int best_a = overlap(best);
  for (int ring = 0; ring < 6 && best_a > 0; ++ring) {
    const int d = 6 + ring * (h + 2);
    const cv::Rect cand[] = {{c.x + d, c.y - h / 2, w, h},          {c.x - d - w, c.y - h / 2, w, h},
                             {c.x - w / 2, c.y - d - h, w, h},      {c.x - w / 2, c.y + d, w, h},
                             {c.x + d, c.y - d - h, w, h},          {c.x - d - w, c.y - d - h, w, h},
                             {c.x + d, c.y + d, w, h},              {c.x - d - w, c.y + d, w, h}};
    for (const auto& r : cand) {
      const int a = overlap(r);
      if (a < best_a) best_a = a, best = r, *moved = true;
      if (a == 0) break;
    }
  }
  return best;
}

/// Ellipse labels last, each where label_place puts it (a leader line when it
/// had to move away), on a white background so that lines do not cross it.
void draw_ellipse_labels(cv::Mat& img, const TopDownLayout& L, const TopDownMap& map, std::size_t n) {
  std::vector<cv::Rect> placed;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& s = map.ellipsoids[i].label;
    if (s.empty()) continue;
    const cv::Point2f cf = L.v.px(map.ellipsoids[i].T.t.head<2>());
    const cv::Point c(cvRound(cf.x), cvRound(cf.y));
    const cv::Size ts = text_size(s, map.label_scale);
    const int w = ts.width + 4, h = ts.height + 6;
    bool moved = false;
    const cv::Rect best = label_place(L, map, placed, c, w, h, &moved);
    placed.push_back(best);
    if (moved) {
      const cv::Point q(std::clamp(c.x, best.x, best.x + best.width), std::clamp(c.y, best.y, best.y + best.height));
      cv::line(img, c, q, kGrey, 1, cv::LINE_AA);
    }
    cv::rectangle(img, best, kWhite, cv::FILLED);
    text(img, s, {best.x + 2, best.y + h - 4}, map.label_scale, kEllipseColour);
  }
}

/// Legend (top left inside the plot) and scale bar (bottom right: a nice length near 1/5 width).
void draw_top_down_legend(cv::Mat& img, const TopDownLayout& L, const TopDownMap& map) {
  const int left = L.left, top = L.top, pw = L.pw, ph = L.ph;
  int ly = top + 18;
  auto legend = [&](const cv::Scalar& c, const std::string& name) {
    cv::line(img, {left + 10, ly - 4}, {left + 35, ly - 4}, c, 2, cv::LINE_AA);
    text(img, name, {left + 42, ly}, 0.45, kBlack);
    ly += 18;
  };
  if (!map.boxes.empty()) legend(kBoxColour, "ground-truth box");
  if (!map.ellipsoids.empty()) legend(kEllipseColour, "estimated ellipsoid");
  for (std::size_t i = 0; i < map.trajectories.size(); ++i) {
    const auto& t = map.trajectories[i];
    legend(bgr(t.has_color ? t.color : palette(i)), t.name.empty() ? "trajectory" : t.name);
  }

  const double len = nice_step(pw / L.v.s, 5);
  const int bar = cvRound(len * L.v.s);
  const int bx1 = left + pw - 15, bx0 = bx1 - bar, by = top + ph - 15;
  cv::line(img, {bx0, by}, {bx1, by}, kBlack, 3);
  cv::line(img, {bx0, by - 5}, {bx0, by + 5}, kBlack, 1);
  cv::line(img, {bx1, by - 5}, {bx1, by + 5}, kBlack, 1);
  const std::string ls = fmt_tick(len, len) + " m";
  text(img, ls, {(bx0 + bx1) / 2 - text_size(ls, 0.45).width / 2, by - 8}, 0.45, kBlack);
}

}  // namespace

bool write_top_down_png(const std::string& path, const TopDownMap& map_in, Diagnostics& diag, std::size_t* left_out) {
  if (!check_size(path, map_in.width, map_in.height, diag)) return false;
  if (map_in.fixed_view && !(map_in.view_x1 > map_in.view_x0 && map_in.view_y1 > map_in.view_y0)) {
    diag.error(path, 0, "empty fixed view");
    return false;
  }
  cv::Mat img(map_in.height, map_in.width, CV_8UC3, kWhite);
  const TopDownMap map = visible_part(map_in, left_out);
  const TopDownShapes sh = shapes_xy(map);
  const TopDownLayout L = fit_layout(map, sh);
  draw_top_down_axes(img, L, map);

  // The shapes and labels are drawn on a copy whose plot area alone is copied
  // back (lines clipped to the plot).
  cv::Mat frame = img;
  img = frame.clone();
  draw_top_down_shapes(img, L, map, sh);
  draw_ellipse_labels(img, L, map, sh.ells.size());
  img(L.area).copyTo(frame(L.area));
  img = frame;
  cv::rectangle(img, L.area, kGrey, 1);

  draw_top_down_legend(img, L, map);
  return save(path, img, diag);
}

namespace {

/// Point k of a series is drawn: x, y (and its band, if any) finite.
bool finite_point(const Series& s, std::size_t k) {
  return k < s.y.size() && std::isfinite(s.x[k]) && std::isfinite(s.y[k]) &&
         (s.band.empty() || (k < s.band.size() && std::isfinite(s.band[k])));
}

/// The plot area of a line plot in the image and the data range it shows.
struct LinePlotFrame {
  int left = 75, top = 0, pw = 0, ph = 0;
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  cv::Point2f px(double x, double y) const {
    return cv::Point2f(static_cast<float>(left + (x - xmin) / (xmax - xmin) * pw),
                       static_cast<float>(top + (ymax - y) / (ymax - ymin) * ph));
  }
};

cv::Point to_px16(cv::Point2f p) { return cv::Point(cvRound(p.x * 16.0f), cvRound(p.y * 16.0f)); }

/// The range of every finite point and band, padded by 5 % in y (not below
/// zero when zero is included), in the plot area left after the margins.
LinePlotFrame fit_line_plot(const LinePlot& plot) {
  LinePlotFrame f;
  const int right = 20, bottom = 60;
  f.top = plot.title.empty() ? 20 : 45;
  f.pw = plot.width - f.left - right;
  f.ph = plot.height - f.top - bottom;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const auto& s : plot.series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!finite_point(s, k)) continue;
      const double b = s.band.empty() ? 0.0 : std::fabs(s.band[k]);
      xmin = std::min(xmin, s.x[k]);
      xmax = std::max(xmax, s.x[k]);
      ymin = std::min(ymin, s.y[k] - b);
      ymax = std::max(ymax, s.y[k] + b);
    }
  if (!(xmax >= xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (plot.y_include_zero) ymin = std::min(ymin, 0.0), ymax = std::max(ymax, 0.0);
  if (xmax - xmin < 1e-12) xmin -= 0.5, xmax += 0.5;
  if (ymax - ymin < 1e-12) ymin -= 0.5, ymax += 0.5;
  const double ypad = 0.05 * (ymax - ymin);
  if (!(plot.y_include_zero && ymin == 0.0)) ymin -= ypad;
  ymax += ypad;
  f.xmin = xmin, f.xmax = xmax, f.ymin = ymin, f.ymax = ymax;
  return f;
}

/// Grid, ticks, tick labels, frame, title and axis labels (the y label turned 90 degrees).
void draw_line_plot_axes(cv::Mat& img, const LinePlotFrame& f, const LinePlot& plot) {
  const int left = f.left, top = f.top, pw = f.pw, ph = f.ph;
  const double xs = nice_step(f.xmax - f.xmin, 8), ys = nice_step(f.ymax - f.ymin, 6);
  for (double x : nice_ticks(f.xmin, f.xmax, 8)) {
    const int p = cvRound(f.px(x, f.ymin).x);
    cv::line(img, {p, top}, {p, top + ph}, kLightGrey, 1);
    cv::line(img, {p, top + ph}, {p, top + ph + 5}, kBlack, 1);
    const std::string s = fmt_tick(x, xs);
    text(img, s, {p - text_size(s, 0.45).width / 2, top + ph + 22}, 0.45, kBlack);
  }
  for (double y : nice_ticks(f.ymin, f.ymax, 6)) {
    const int p = cvRound(f.px(f.xmin, y).y);
    cv::line(img, {left, p}, {left + pw, p}, kLightGrey, 1);
    cv::line(img, {left - 5, p}, {left, p}, kBlack, 1);
    const std::string s = fmt_tick(y, ys);
    text(img, s, {left - 9 - text_size(s, 0.45).width, p + 5}, 0.45, kBlack);
  }
  cv::rectangle(img, cv::Rect(left, top, pw, ph), kBlack, 1);
  if (!plot.title.empty())
    text(img, plot.title, {left + pw / 2 - text_size(plot.title, 0.65).width / 2, 28}, 0.65, kBlack);
  if (!plot.x_label.empty())
    text(img, plot.x_label, {left + pw / 2 - text_size(plot.x_label, 0.5).width / 2, plot.height - 14}, 0.5,
         kBlack);
  if (!plot.y_label.empty()) {
    // Rotated y label: draw horizontally on a strip, turn it 90 degrees.
    const cv::Size ts = text_size(plot.y_label, 0.5);
    cv::Mat strip(ts.height + 10, ts.width + 4, CV_8UC3, kWhite);
    text(strip, plot.y_label, {2, ts.height + 3}, 0.5, kBlack);
    cv::Mat rot;
    cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = std::max(0, top + ph / 2 - rot.rows / 2);
    if (rot.cols <= left && y0 + rot.rows <= img.rows) rot.copyTo(img(cv::Rect(4, y0, rot.cols, rot.rows)));
  }
}

/// Bands (translucent), then lines; clipped to the plot area.
void draw_series(cv::Mat& img, const LinePlotFrame& f, const LinePlot& plot) {
  cv::Mat plot_img = img(cv::Rect(f.left, f.top, f.pw, f.ph));
  const cv::Point shift(-f.left * 16, -f.top * 16);
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    if (s.band.empty()) continue;
    std::vector<cv::Point> poly;
    for (std::size_t k = 0; k < s.x.size(); ++k)
      if (finite_point(s, k)) poly.push_back(to_px16(f.px(s.x[k], s.y[k] + std::fabs(s.band[k]))) + shift);
    for (std::size_t k = s.x.size(); k-- > 0;)
      if (finite_point(s, k)) poly.push_back(to_px16(f.px(s.x[k], s.y[k] - std::fabs(s.band[k]))) + shift);
    if (poly.size() < 3) continue;
    cv::Mat overlay = plot_img.clone();
    const cv::Point* pts = poly.data();
    const int n = static_cast<int>(poly.size());
    cv::fillPoly(overlay, &pts, &n, 1, series_colour(s, i), cv::LINE_AA, 4);
    cv::addWeighted(overlay, 0.25, plot_img, 0.75, 0.0, plot_img);
  }
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    std::vector<cv::Point> line;
    for (std::size_t k = 0; k < s.x.size(); ++k)
      if (finite_point(s, k)) line.push_back(to_px16(f.px(s.x[k], s.y[k])) + shift);
    if (line.size() == 1)
      cv::circle(plot_img, line[0], 3 * 16, series_colour(s, i), cv::FILLED, cv::LINE_AA, 4);
    polyline(plot_img, line, false, series_colour(s, i), 2);
  }
}

/// Legend of the named series, top right inside the plot.
void draw_line_plot_legend(cv::Mat& img, const LinePlotFrame& f, const LinePlot& plot) {
  int wmax = 0, rows = 0;
  for (const auto& s : plot.series)
    if (!s.name.empty()) wmax = std::max(wmax, text_size(s.name, 0.45).width), ++rows;
  if (rows == 0) return;
  const int lw = wmax + 50, lh = rows * 20 + 8, lx = f.left + f.pw - lw - 8, ly0 = f.top + 8;
  cv::rectangle(img, cv::Rect(lx, ly0, lw, lh), kWhite, cv::FILLED);
  cv::rectangle(img, cv::Rect(lx, ly0, lw, lh), kGrey, 1);
  int ly = ly0 + 18;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    if (s.name.empty()) continue;
    if (!s.band.empty())
      cv::rectangle(img, cv::Rect(lx + 8, ly - 10, 28, 12), series_colour(s, i) * 0.25 + kWhite * 0.75, cv::FILLED);
    cv::line(img, {lx + 8, ly - 4}, {lx + 36, ly - 4}, series_colour(s, i), 2, cv::LINE_AA);
    text(img, s.name, {lx + 42, ly}, 0.45, kBlack);
    ly += 20;
  }
}

}  // namespace

bool write_line_plot_png(const std::string& path, const LinePlot& plot, Diagnostics& diag) {
  if (!check_size(path, plot.width, plot.height, diag)) return false;
  cv::Mat img(plot.height, plot.width, CV_8UC3, kWhite);
  const LinePlotFrame f = fit_line_plot(plot);
  draw_line_plot_axes(img, f, plot);
  draw_series(img, f, plot);
  cv::rectangle(img, cv::Rect(f.left, f.top, f.pw, f.ph), kBlack, 1);
  draw_line_plot_legend(img, f, plot);
  return save(path, img, diag);
}

Series mean_std_series(const std::vector<IouCurve>& curves, double step) {
  Series out;
  out.name = "mean +- std";
  if (!(step > 0)) return out;
  double tmax = 0;
  for (const auto& c : curves)
    if (!c.dt_s.empty()) tmax = std::max(tmax, c.dt_s.back());
  const std::size_t n = static_cast<std::size_t>(std::floor(tmax / step + 1e-9)) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = step * static_cast<double>(k);
    double sum = 0, sq = 0;
    int cnt = 0;
    for (const auto& c : curves) {
      if (c.dt_s.empty() || t > c.dt_s.back() + 1e-9) continue;
      // Last snapshot at or before t (curves start at dt 0).
      std::size_t j = 0;
      while (j + 1 < c.dt_s.size() && c.dt_s[j + 1] <= t + 1e-9) ++j;
      const double v = c.iou_err[j];
      sum += v;
      sq += v * v;
      ++cnt;
    }
    if (cnt == 0) continue;
    const double mean = sum / cnt;
    out.x.push_back(t);
    out.y.push_back(mean);
    out.band.push_back(std::sqrt(std::max(0.0, sq / cnt - mean * mean)));
  }
  return out;
}

LinePlot iou_error_plot(const EvalResult& r, double step) {
  LinePlot p;
  p.title = "3D IoU error over time";
  p.x_label = "time since first observation [s]";
  p.y_label = "1 - IoU";
  p.y_include_zero = true;
  for (const auto& c : r.curves) {
    Series s;
    s.name = c.label + "#" + std::to_string(c.est_id);
    s.x = c.dt_s;
    s.y = c.iou_err;
    p.series.push_back(std::move(s));
  }
  if (r.curves.size() >= 2) {
    Series m = mean_std_series(r.curves, step);
    m.has_color = true;
    m.color = Rgb{0, 0, 0};
    p.series.push_back(std::move(m));
  }
  return p;
}

}  // namespace objslam::eval
