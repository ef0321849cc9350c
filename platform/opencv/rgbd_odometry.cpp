#include "objslam/platform/rgbd_odometry.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

namespace objslam::platform {
namespace {

constexpr double kPi = 3.14159265358979323846;

Pose from_rt(const cv::Mat& Rt) {  // 4x4 CV_64F
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = Rt.at<double>(r, c);
    p.t(r) = Rt.at<double>(r, 3);
  }
  return p;
}

cv::Mat to_rt(const Pose& p) {
  cv::Mat Rt = cv::Mat::eye(4, 4, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) Rt.at<double>(r, c) = p.R(r, c);
    Rt.at<double>(r, 3) = p.t(r);
  }
  return Rt;
}

// Nearest rotation (via the normalised quaternion); false if R is far from SO(3).
bool orthonormalize(Mat3& R) {
  if (!R.allFinite()) return false;
  if ((R.transpose() * R - Mat3::Identity()).norm() > 1e-3 || R.determinant() < 0.5) return false;
  R = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  return true;
}

double rot_deg(const Mat3& R) { return so3::Log(R).norm() * 180.0 / kPi; }

bool to_gray(const hal::ColourView& v, cv::Mat& gray) {
  if (!v.valid()) return false;
  using F = hal::ColourView::Format;
  void* data = const_cast<std::uint8_t*>(v.data);
  if (v.format == F::kGray8) {
    cv::Mat(v.height, v.width, CV_8UC1, data, v.stride_bytes).copyTo(gray);
    return true;
  }
  const cv::Mat c(v.height, v.width, CV_8UC3, data, v.stride_bytes);
  cv::cvtColor(c, gray, v.format == F::kRGB8 ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  return true;
}

bool to_depth_m(const DepthView& d, cv::Mat& out) {
  if (!d.valid()) return false;
  void* data = const_cast<void*>(d.data);
  if (d.kind == DepthView::Kind::kRawU16) {
    cv::Mat(d.height, d.width, CV_16UC1, data, d.stride_bytes).convertTo(out, CV_32F, d.metres_per_unit);
    return true;
  }
  cv::Mat(d.height, d.width, CV_32FC1, data, d.stride_bytes).copyTo(out);
  cv::patchNaNs(out, 0.0);
  return true;
}

}  // namespace

struct RgbdOdometry::Impl {
  RgbdOdometryOptions opt;
  Stats stats;
  cv::Ptr<cv::ORB> orb;
  cv::BFMatcher matcher{cv::NORM_HAMMING};
  cv::Ptr<cv::rgbd::RgbdICPOdometry> icp;
  cv::Mat K;

  bool have_kf = false;
  Pose T_w_kf, T_w_prev, T_w_prevprev;
  int n_poses = 0;
  std::vector<cv::Point3f> kf_points;  // keyframe camera frame
  cv::Mat kf_desc;                     // rows match kf_points
  cv::Ptr<cv::rgbd::OdometryFrame> kf_frame;
  int lost_run = 0;

  void make_keyframe(const cv::Mat& gray, const cv::Mat& depth, const std::vector<cv::KeyPoint>& kps,
                     const cv::Mat& desc, const cv::Ptr<cv::rgbd::OdometryFrame>& frame, const Pose& T_w_c,
                     const Intrinsics& in) {
    (void)gray;
    kf_points.clear();
    cv::Mat d;
    std::vector<int> rows;
    for (int i = 0; i < static_cast<int>(kps.size()); ++i) {
      const int u = static_cast<int>(std::lround(kps[i].pt.x));
      const int v = static_cast<int>(std::lround(kps[i].pt.y));
      if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
      const double z = static_cast<double>(depth.at<float>(v, u));
      if (!(z > opt.min_depth_m && z < opt.max_depth_m)) continue;
      const double x = (static_cast<double>(kps[i].pt.x) - in.cx) / in.fx * z;
      const double y = (static_cast<double>(kps[i].pt.y) - in.cy) / in.fy * z;
      kf_points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      rows.push_back(i);
    }
    kf_desc.create(static_cast<int>(rows.size()), desc.cols, desc.type());
    for (int k = 0; k < static_cast<int>(rows.size()); ++k) desc.row(rows[static_cast<std::size_t>(k)]).copyTo(kf_desc.row(k));
    kf_frame = frame;
    T_w_kf = T_w_c;
    have_kf = true;
    ++stats.keyframes;
  }

  // PnP: T_cur_kf from keyframe 3-D points and current 2-D features.
  bool pnp(const std::vector<cv::KeyPoint>& kps, const cv::Mat& desc, const Pose* guess, Pose& T_cur_kf,
           int& inliers) {
    inliers = 0;
    if (kf_desc.rows < opt.pnp_min_inliers || desc.rows < opt.pnp_min_inliers) return false;
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(kf_desc, desc, knn, 2);
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    for (const auto& m : knn) {
      if (m.size() < 2) continue;
      if (static_cast<double>(m[0].distance) < opt.ratio_test * static_cast<double>(m[1].distance)) {
        obj.push_back(kf_points[static_cast<std::size_t>(m[0].queryIdx)]);
        img.push_back(kps[static_cast<std::size_t>(m[0].trainIdx)].pt);
      }
    }
    if (static_cast<int>(obj.size()) < opt.pnp_min_inliers) return false;
    cv::Mat rvec, tvec;
    bool use_guess = false;
    if (guess) {
      cv::Mat R;
      cv::eigen2cv(guess->R, R);
      cv::Rodrigues(R, rvec);
      cv::eigen2cv(guess->t, tvec);
      use_guess = true;
    }
    std::vector<int> inl;
    cv::theRNG().state = 0x5eed0b5a1ULL;  // deterministic RANSAC
    const bool ok = cv::solvePnPRansac(obj, img, K, cv::noArray(), rvec, tvec, use_guess, opt.pnp_iterations,
                                       static_cast<float>(opt.pnp_reproj_px), 0.999, inl, cv::SOLVEPNP_ITERATIVE);
    inliers = static_cast<int>(inl.size());
    if (!ok || inliers < opt.pnp_min_inliers) return false;
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Mat3 Re;
    Vec3 te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(tvec, te);
    T_cur_kf.R = Re;
    T_cur_kf.t = te;
    return orthonormalize(T_cur_kf.R) && T_cur_kf.allFinite();
  }

  /// The camera matrix of these intrinsics; the ORB detector and the ICP
  /// odometry created on first use.
  void prepare(const Intrinsics& in) {
    K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    if (!orb) orb = cv::ORB::create(opt.orb_features);
    if (!icp) {
      std::vector<int> iters;
      if (opt.icp_levels > 0) iters.assign(static_cast<std::size_t>(opt.icp_levels), std::max(1, opt.icp_iterations));
      // Iterations and gradient thresholds: both or neither (OpenCV resets both otherwise).
      icp = cv::rgbd::RgbdICPOdometry::create(K, static_cast<float>(opt.min_depth_m),
                                              static_cast<float>(opt.max_depth_m),
                                              static_cast<float>(opt.icp_max_depth_diff_m),
                                              cv::rgbd::Odometry::DEFAULT_MAX_POINTS_PART(), iters,
                                              std::vector<float>(iters.size(), 10.0f));
      icp->setMaxTranslation(opt.icp_max_translation_m);
      icp->setMaxRotation(opt.icp_max_rotation_deg);
    }
    icp->setCameraMatrix(K);
  }

  /// ICP: T_cur_kf from `init`; false (T_cur_kf untouched) when it fails or
  /// moves further from `init` than one step may.
  bool run_icp(cv::Ptr<cv::rgbd::OdometryFrame>& cur, const Pose& init, Pose& T_cur_kf) {
    cv::Mat Rt;
    if (!icp->compute(kf_frame, cur, Rt, to_rt(init)) || Rt.empty()) return false;
    Pose T_icp = from_rt(Rt);
    const bool rot_ok = orthonormalize(T_icp.R);
    const Pose step = init.inverse() * T_icp;
    if (!rot_ok || !T_icp.allFinite() || !(step.t.norm() <= opt.max_step_translation_m) ||
        !(rot_deg(step.R) <= opt.max_step_rotation_deg))
      return false;
    T_cur_kf = T_icp;
    return true;
  }

  struct Estimate {
    Pose T_cur_kf;
    int inliers = 0;
    bool have_pnp = false, have_icp = false;
  };

  /// T_cur_kf by ICP and/or PnP, in the order opt.mode says, from the prediction.
  Estimate estimate(const std::vector<cv::KeyPoint>& kps, const cv::Mat& desc,
                    cv::Ptr<cv::rgbd::OdometryFrame>& cur, const Pose& T_cur_kf_pred) {
    using Mode = RgbdOdometryOptions::Mode;
    Estimate e;
    const bool use_pnp = opt.mode != Mode::kIcpOnly;
    const bool use_icp = opt.mode != Mode::kPnpOnly;
    if (opt.mode == Mode::kIcpThenPnp) {
      e.have_icp = run_icp(cur, T_cur_kf_pred, e.T_cur_kf);
      if (!e.have_icp) e.have_pnp = pnp(kps, desc, &T_cur_kf_pred, e.T_cur_kf, e.inliers);
    } else {
      if (use_pnp) e.have_pnp = pnp(kps, desc, &T_cur_kf_pred, e.T_cur_kf, e.inliers);
      if (use_icp) e.have_icp = run_icp(cur, e.have_pnp ? e.T_cur_kf : T_cur_kf_pred, e.T_cur_kf);
    }
    stats.last_inliers = e.inliers;
    return e;
  }

  /// out's pose and covariance from the estimate, or the prediction with a
  /// large covariance when tracking is lost (out.valid false); never NaN.
  void measure(const Estimate& e, const Pose& T_w_pred, hal::OdometryMeasurement& out) {
    Mat6 cov = Mat6::Zero();
    Pose T_w_cur;
    if (e.have_icp || e.have_pnp) {
      T_w_cur = T_w_kf * e.T_cur_kf.inverse();
      double st = 0.01, sr = 0.005;
      if (e.have_icp) {
        ++stats.icp_used;
      } else {
        ++stats.pnp_used;
        const double s = std::sqrt(100.0 / std::max(e.inliers, 1));
        st *= s;
        sr *= s;
      }
      cov.diagonal() << st * st, st * st, st * st, sr * sr, sr * sr, sr * sr;
      out.valid = true;
      lost_run = 0;
    } else {
      T_w_cur = T_w_pred;
      cov.diagonal() << 1.0, 1.0, 1.0, 0.25, 0.25, 0.25;
      ++stats.lost;
      ++lost_run;
    }
    if (!orthonormalize(T_w_cur.R) || !T_w_cur.allFinite()) {  // never hand out NaN
      T_w_cur = T_w_prev;
      out.valid = false;
    }
    out.pose = T_w_cur;
    out.covariance = cov;
  }

  bool update(const hal::RgbdFrame& frame, hal::OdometryMeasurement& out) {
    out.t_ns = frame.t_ns;
    out.kind = hal::OdometryMeasurement::Kind::kAbsolute;
    out.valid = false;
    const Intrinsics& in = frame.intrinsics;
    cv::Mat gray, depth;
    if (in.fx <= 0 || in.fy <= 0 || !to_gray(frame.colour, gray) || !to_depth_m(frame.depth, depth)) return false;
    if (depth.size() != gray.size()) return false;
    ++stats.frames;
    prepare(in);

    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    if (opt.mode != RgbdOdometryOptions::Mode::kIcpOnly) orb->detectAndCompute(gray, cv::noArray(), kps, desc);
    cv::Ptr<cv::rgbd::OdometryFrame> cur = cv::rgbd::OdometryFrame::create(gray, depth);

    if (!have_kf) {
      make_keyframe(gray, depth, kps, desc, cur, Pose::Identity(), in);
      T_w_prev = T_w_prevprev = Pose::Identity();
      n_poses = 1;
      out.pose = Pose::Identity();
      out.covariance = Mat6::Identity() * 1e-6;
      out.valid = true;
      return true;
    }

    // Constant-velocity prediction (zero velocity right after a lost frame).
    Pose T_w_pred = T_w_prev;
    if (n_poses >= 2 && lost_run == 0) T_w_pred = T_w_prev * (T_w_prevprev.inverse() * T_w_prev);
    const Pose T_cur_kf_pred = T_w_pred.inverse() * T_w_kf;
    const Estimate e = estimate(kps, desc, cur, T_cur_kf_pred);
    measure(e, T_w_pred, out);
    const Pose T_w_cur = out.pose;

    using Mode = RgbdOdometryOptions::Mode;
    const Pose T_kf_cur = T_w_kf.inverse() * T_w_cur;
    const bool far = T_kf_cur.t.norm() > opt.keyframe_translation_m || rot_deg(T_kf_cur.R) > opt.keyframe_rotation_deg;
    // Few PnP inliers only matter where PnP carries the estimate.
    const bool weak = (opt.mode == Mode::kPnpOnly || opt.mode == Mode::kPnpThenIcp) && e.inliers < opt.keyframe_min_inliers;
    if (out.valid && (far || weak)) {
      make_keyframe(gray, depth, kps, desc, cur, T_w_cur, in);
    } else if (!out.valid && lost_run >= opt.max_lost) {
      make_keyframe(gray, depth, kps, desc, cur, T_w_cur, in);
      ++stats.relocal_resets;
      lost_run = 0;
    }
    T_w_prevprev = T_w_prev;
    T_w_prev = T_w_cur;
    ++n_poses;
    return out.valid;
  }
};

RgbdOdometry::RgbdOdometry(RgbdOdometryOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = options;
}
RgbdOdometry::~RgbdOdometry() = default;
bool RgbdOdometry::update(const hal::RgbdFrame& frame, hal::OdometryMeasurement& out) {
  return impl_->update(frame, out);
}
void RgbdOdometry::reset() {
  const RgbdOdometryOptions o = impl_->opt;
  impl_ = std::make_unique<Impl>();
  impl_->opt = o;
}
const RgbdOdometry::Stats& RgbdOdometry::stats() const { return impl_->stats; }

}  // namespace objslam::platform
