// The core solver; see solver.hpp and docs/SOLVER.md.
#include "objslam/core/solver/solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>

#include "objslam/core/solver/dense_cholesky.hpp"

namespace objslam {

namespace {

using Mat69 = Eigen::Matrix<double, 6, 9>;

constexpr int kObsPerKf = static_cast<int>(cap::kMaxObsPerKeyframe);
constexpr int kLm = static_cast<int>(cap::kMaxLandmarks);
constexpr int kHistory = static_cast<int>(cap::kBatchKeyframes);

// Landmark terms (per landmark, each valid or dropped per linearisation).
enum : int { kTermSize = 0, kTermOrient, kTermCentroid, kTermWeak, kTermMarg, kTermFixed, kNumLmTerms };
constexpr int kFixed = static_cast<int>(cap::kFixedObsPerLandmark);

/// A box observation whose keyframe left the window, kept as a landmark-only
/// factor at that keyframe's final pose (SolverParams::fixed_observations).
/// The depth centroid observation that may come with a box (centroid_obs.hpp).
struct CentroidMeas {
  bool has = false;
  Vec3 c = Vec3::Zero();  ///< landmark centre in the camera frame (m)
  double sigma = 0;       ///< m
};

/// The surface depth observation that may come with a box (depth_obs.hpp).
struct DepthMeas {
  bool has = false;
  DepthMeasurement m;
};

struct FixedObs {
  Pose T;
  Box z = Box::Zero();
  BoxMask mask;
  double w = 1;  ///< correlation weight (SolverParams::box_corr_angle_deg)
  CentroidMeas cm;
  DepthMeas dm;
};

struct ObsData {
  int lm = -1;  ///< landmark slot
  /// Unique per observation (Impl::obs_serial, never reused; 0: none): the
  /// memo's test of z, mask, w, cm and dm, which are set only when the
  /// observation is added (remove_landmark moves them with the serial).
  std::uint64_t serial = 0;
  Box z = Box::Zero();
  BoxMask mask;
  double w = 1;  ///< correlation weight (SolverParams::box_corr_angle_deg)
  CentroidMeas cm;
  DepthMeas dm;
};

/// One observation in one linearisation buffer. H_pl (J_x^T J_q) is not
/// copied: it points at the evaluation's own product (the memo entry online,
/// Impl::obs_Hpl in batch mode), nullptr where the block is zero (gated,
/// immature landmark or dropped term).
struct ObsLin {
  const Mat69* H_pl = nullptr;
  double cost = 0;
  bool valid = false;
};

/// One evaluated box term in the form the normal equations take it: cost,
/// chi^2 and the products of its Jacobians (J_x w.r.t. the pose, J_q w.r.t.
/// the quadric) with each other and with the residual r. Formed once per
/// evaluation and then only added: a product stored and added later has the
/// bits of the same product added in place. The symmetric products are kept
/// as their upper triangles (column by column): every entry (i, j) of J^T J is
/// formed as the same sum of the same products as (j, i) (kernels.hpp, add_AtB;
/// a * b == b * a in IEEE arithmetic), so the two triangles are bit-identical
/// and the lower one is the upper one's copy (add_sym, set_sym; checked bit for
/// bit on every evaluation of the native suites and objslam-bench-solver,
/// 2026-12-17).
struct BoxLin {
  double cost = 0;
  double chi2 = 0;
  Mat69 JxtJq = Mat69::Zero();  ///< J_x^T J_q (= H_pl)
  Vec6 Jxtr = Vec6::Zero();     ///< J_x^T r
  Vec9 Jqtr = Vec9::Zero();     ///< J_q^T r
  double JxtJx[21] = {};        ///< J_x^T J_x, upper triangle
  double JqtJq[45] = {};        ///< J_q^T J_q, upper triangle
};

/// The upper triangle of a symmetric N x N matrix, column by column.
template <int N>
inline void pack_upper(const Eigen::Matrix<double, N, N>& H, double* p) {
  for (int j = 0; j < N; ++j)
    for (int i = 0; i <= j; ++i) *p++ = H(i, j);
}
/// H += the symmetric matrix whose upper triangle is p: every entry gets the
/// addend it got from the full matrix.
template <int N>
inline void add_sym(const double* p, Eigen::Matrix<double, N, N>* H) {
  for (int j = 0; j < N; ++j, p += j) {
    for (int i = 0; i <= j; ++i) (*H)(i, j) += p[i];  // contiguous in both
    for (int i = 0; i < j; ++i) (*H)(j, i) += p[i];
  }
}
/// Upper triangles, entry by entry: a += b.
template <int N>
inline void add_upper(const double* b, double* a) {
  for (int k = 0; k < N * (N + 1) / 2; ++k) a[k] += b[k];
}
/// H = the symmetric matrix whose upper triangle is p.
template <int N>
inline void set_sym(const double* p, Eigen::Matrix<double, N, N>* H) {
  for (int j = 0; j < N; ++j)
    for (int i = 0; i <= j; ++i) (*H)(i, j) = (*H)(j, i) = *p++;
}

/// A BoxLin's products while they are formed (full symmetric blocks).
struct BoxProducts {
  Mat6 JxtJx;
  Mat9 JqtJq;
};

/// The centroid term of an observation at (T, q); false when it has none or it does not evaluate.
inline bool centroid_term(const Pose& T, const Quadric& q, const CentroidMeas& cm, double w, const FactorParams& fp,
                          CentroidObsEval* e) {
  return cm.has && eval_centroid_obs(T, q, cm.c, cm.sigma, fp, e, w) == Status::kOk;
}

/// out += A^T B for R-row A (R x M) and B (R x N): plain loops in a fixed
/// order, so that every target forms the same bits (-ffp-contract=off).
template <int R, int M, int N, typename Out>
inline void add_AtB(const Eigen::Matrix<double, R, M>& A, const Eigen::Matrix<double, R, N>& B, Out* out) {
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < N; ++j) {
      double a = 0;
      for (int k = 0; k < R; ++k) a += A(k, i) * B(k, j);
      (*out)(i, j) += a;
    }
}

/// The depth term of an observation at (T, q): kOk with *e set, kNotFound
/// when it has none, else the failure (then the observation is dropped with
/// its box at that state, so that two states' costs compare the same terms).
inline Status depth_term(const Pose& T, const Quadric& q, const DepthMeas& dm, double w, const FactorParams& fp,
                         DepthObsEval* e) {
  return dm.has ? eval_depth_obs(T, q, dm.m, fp, e, w) : Status::kNotFound;
}

/// Whether a depth_term status lets its observation in: the term evaluated
/// (kOk) or there is none (kNotFound). Any other status drops the whole
/// observation, box included.
inline bool depth_ok_or_absent(Status ds) { return ds == Status::kOk || ds == Status::kNotFound; }

/// Adds a depth term's Jacobian products (one row) to a box's.
inline void add_depth_products(const DepthObsEval& e, BoxProducts* P, BoxLin* L) {
  const Eigen::Matrix<double, 1, 1> r(e.r);
  add_AtB<1, 6, 6>(e.J_x, e.J_x, &P->JxtJx);
  add_AtB<1, 6, 9>(e.J_x, e.J_q, &L->JxtJq);
  add_AtB<1, 6, 1>(e.J_x, r, &L->Jxtr);
  add_AtB<1, 9, 9>(e.J_q, e.J_q, &P->JqtJq);
  add_AtB<1, 9, 1>(e.J_q, r, &L->Jqtr);
  L->cost += e.cost;  // chi2 stays the box's own (the pose gate's 4-dof test)
}

/// out += A^T B for 3-row A (3 x M) and B (3 x N): plain loops in a fixed
/// order, so that every target forms the same bits (-ffp-contract=off).
template <int M, int N, typename Out>
inline void add_AtB3(const Eigen::Matrix<double, 3, M>& A, const Eigen::Matrix<double, 3, N>& B, Out* out) {
  add_AtB<3, M, N>(A, B, out);
}

/// Adds a centroid term's Jacobian products to a box's.
inline void add_centroid_products(const CentroidObsEval& e, BoxProducts* P, BoxLin* L) {
  const Eigen::Matrix<double, 3, 1> r = e.r;
  add_AtB3<6, 6>(e.J_x, e.J_x, &P->JxtJx);
  add_AtB3<6, 9>(e.J_x, e.J_q, &L->JxtJq);
  add_AtB3<6, 1>(e.J_x, r, &L->Jxtr);
  add_AtB3<9, 9>(e.J_q, e.J_q, &P->JqtJq);
  add_AtB3<9, 1>(e.J_q, r, &L->Jqtr);
  L->cost += e.cost;  // chi2 stays the box's own (the pose gate's 4-dof test)
}

/// eval_box at (T, q) as a BoxLin, plus its centroid and depth terms when it
/// has them; false (and *out untouched) where eval_box or its depth term fails.
/// validated: T and q passed the tests of eval_box_validated (box_factor.hpp),
/// checked by the caller once per pose and quadric (K is checked by init()).
inline bool box_lin(const Pose& T, const Quadric& q, const Intrinsics& K, const ObsData& o, const FactorParams& fp,
                    BoxLin* out, bool validated = false) {
  BoxEval e;
  const Status bs = validated ? eval_box_validated(T, q, K, o.z, o.mask, fp, &e, o.w)
                              : eval_box(T, q, K, o.z, o.mask, fp, &e, o.w);
  if (bs != Status::kOk) return false;
  DepthObsEval de;
  const Status ds = depth_term(T, q, o.dm, o.w, fp, &de);
  if (!depth_ok_or_absent(ds)) return false;
  out->cost = e.cost;
  out->chi2 = e.chi2;
  // J_x^T J_x, J_x^T r, J_x^T J_q, J_q^T J_q, J_q^T r with the bits of Eigen's products (kernels.hpp).
  BoxProducts P;
  dense::kernels().box_products(e.J_x.data(), e.J_q.data(), e.r.data(), P.JxtJx.data(), out->Jxtr.data(),
                                out->JxtJq.data(), P.JqtJq.data(), out->Jqtr.data());
  CentroidObsEval ce;
  if (centroid_term(T, q, o.cm, o.w, fp, &ce)) add_centroid_products(ce, &P, out);
  if (ds == Status::kOk) add_depth_products(de, &P, out);
  pack_upper<6>(P.JxtJx, out->JxtJx);
  pack_upper<9>(P.JqtJq, out->JqtJq);
  return true;
}

/// Cost of one observation (box, centroid and depth terms) at (T, q); false
/// where the box or its depth term does not evaluate (as box_lin).
inline bool obs_cost(const Pose& T, const Quadric& q, const Intrinsics& K, const Box& z, const BoxMask& mask, double w,
                     const CentroidMeas& cm, const DepthMeas& dm, const FactorParams& fp, double* cost) {
  BoxEval e;
  if (eval_box(T, q, K, z, mask, fp, &e, w) != Status::kOk) return false;
  DepthObsEval de;
  const Status ds = depth_term(T, q, dm, w, fp, &de);
  if (!depth_ok_or_absent(ds)) return false;
  *cost = e.cost;
  CentroidObsEval ce;
  if (centroid_term(T, q, cm, w, fp, &ce)) *cost += ce.cost;
  if (ds == Status::kOk) *cost += de.cost;
  return true;
}

/// The last evaluation of one observation in one linearisation buffer, with
/// every input it depends on besides K and FactorParams (fixed by init()):
/// the pose and quadric by the stamps of their buffer's records (StateStamp),
/// the observation's own data (box, mask, weight, centroid and depth
/// measurements) by its serial, which stands for them (ObsData::serial).
/// 1128 B an entry (1336 B with its own copies of the pose and the quadric,
/// 1888 B with full products).
/// eval_box is a pure function, so an input that is bit-identical gives the
/// stored result exactly. It pays at the start of optimize(): the buffer
/// then holds the last accepted linearisation, and every observation whose
/// pose and landmark have not moved since (all but the new keyframe's and
/// the settled ones) is neither re-projected (callgrind: the first
/// linearisation was about a quarter of the box evaluations of a frame) nor
/// its Jacobian products formed again; the marginalisation of the oldest
/// keyframe finds its boxes here too.
struct ObsMemo {
  std::uint64_t serial = 0;  ///< the observation's ObsData::serial; 0: empty
  std::uint64_t pose_stamp = 0, quadric_stamp = 0;  ///< StateStamp::stamp of the inputs
  bool ok = false;
  BoxLin lin;
};

inline bool same_bits(const Pose& a, const Pose& b) {
  return std::memcmp(a.R.data(), b.R.data(), sizeof(double) * 9) == 0 &&
         std::memcmp(a.t.data(), b.t.data(), sizeof(double) * 3) == 0;
}
inline bool same_bits(const Quadric& a, const Quadric& b) {
  return a.shape == b.shape && std::memcmp(a.R.data(), b.R.data(), sizeof(double) * 9) == 0 &&
         std::memcmp(a.t.data(), b.t.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.s.data(), b.s.data(), sizeof(double) * 3) == 0;
}

/// One buffer's record of a keyframe's pose (V = Pose) or a landmark's
/// quadric (V = Quadric) for the memo: the value last given and a stamp that
/// changes whenever the value's bits do (Impl::stamp_seq, never reused; 0:
/// none). A memo entry whose stamps equal the records' was evaluated at the
/// records' values. The pose (96 B) and quadric (128 B) are so kept once per
/// keyframe and landmark, not in every entry, and compared once per
/// linearisation, not once per observation.
template <typename V>
struct StateStamp {
  V value;
  std::uint64_t stamp = 0;
};
/// The stamp of v in record r: r's own while v has its bits, else a new one.
template <typename V>
inline std::uint64_t restamp(const V& v, StateStamp<V>* r, std::uint64_t* seq) {
  if (r->stamp == 0 || !same_bits(r->value, v)) {
    r->value = v;
    r->stamp = ++*seq;
  }
  return r->stamp;
}

/// box_lin through the memo m (see ObsMemo) at the state whose records have
/// the stamps pose_stamp and quadric_stamp; nullptr where eval_box fails.
inline const BoxLin* box_lin_memo(const Pose& T, const Quadric& q, std::uint64_t pose_stamp,
                                  std::uint64_t quadric_stamp, const Intrinsics& K, const ObsData& o,
                                  const FactorParams& fp, ObsMemo* m, bool validated) {
  const bool hit = m->serial != 0 && m->serial == o.serial && m->pose_stamp == pose_stamp &&
                   m->quadric_stamp == quadric_stamp;
  if (!hit) {
    m->ok = box_lin(T, q, K, o, fp, &m->lin, validated);
    m->pose_stamp = pose_stamp;
    m->quadric_stamp = quadric_stamp;
    m->serial = o.serial;
  }
  return m->ok ? &m->lin : nullptr;
}

struct PoseLin {
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  Mat6 H_prev = Mat6::Zero();  ///< block (this, previous window pose) from odometry
  double prior_cost = 0, odom_cost = 0;
  bool prior_valid = false, odom_valid = false;
};

struct LmLin {
  Mat9 H = Mat9::Zero();
  Vec9 g = Vec9::Zero();
  std::array<double, kNumLmTerms> cost{};
  std::array<bool, kNumLmTerms> valid{};
};

struct KfSlot {
  std::int64_t id = -1, t_ns = 0;
  Pose T, T_trial;
  bool has_odom = false;
  Pose odom;
  Mat6 odom_W = Mat6::Zero();
  bool has_prior = false;
  Pose prior_ref;
  Mat6 prior_A = Mat6::Zero();
  Vec6 prior_b = Vec6::Zero();
  int n_obs = 0;
};

struct LmSlot {
  bool used = false;
  /// Reported ill-conditioned at the start of the last solve it was active in
  /// (Solver::report_ill_conditioned).
  bool ill_conditioned = false;
  /// Some observation brought depth (a centroid or a surface depth term).
  bool depth_seen = false;
  std::uint32_t id = 0;
  Quadric q, q_trial, initial;
  LandmarkPriors pr;
  bool has_marg = false;
  Quadric marg_ref;
  Mat9 marg_H = Mat9::Zero(), marg_A = Mat9::Zero();
  Vec9 marg_g = Vec9::Zero(), marg_b = Vec9::Zero();
  std::int64_t last_seen = -1;
  std::uint32_t n_obs_total = 0;
  int window_obs = 0;
  std::uint64_t added_seq = 0;
  // Maturity (SolverParams::mature_*): the first observing camera centre and
  // the largest parallax seen at the landmark's centroid.
  bool mature = false;
  // A box landmark (QuadricShape::kBox) is solved as its inscribed ellipsoid
  // until it is mature (SolverParams::box_after_maturity): a box's outline
  // has local minima in yaw that the ellipsoid's has not, and a young box
  // landmark keeps the yaw it was created with (docs/GEOMETRY.md).
  bool box_when_mature = false;
  bool has_first_cam = false;
  Vec3 first_cam = Vec3::Zero();
  double parallax_rad = 0;
  // The camera centre and keyframe of the latest observation (correlation
  // weight; last_kf -1: none yet), and the keyframe of the one before it
  // (correlation estimate).
  Vec3 last_cam = Vec3::Zero();
  std::int64_t last_kf = -1, prev_kf = -1;
  // Ring of fixed-pose observations (oldest at fixed_head).
  std::array<FixedObs, kFixed> fixed{};
  int n_fixed = 0, fixed_head = 0;
};

/// Whether a landmark's box factors act on poses: mature and switched on.
inline bool acts_on_poses(const LmSlot& l, const SolverParams& sp) { return sp.objects_act_on_poses && l.mature; }
/// Whether one evaluated box term enters the pose blocks: its landmark acts
/// on poses and the box is inside the chi^2 gate (FactorParams).
inline bool couples_pose(const LmSlot& l, double chi2, const SolverParams& sp, const FactorParams& fp) {
  return acts_on_poses(l, sp) && chi2 <= fp.box_pose_gate_chi2;
}
/// Sum of the valid terms of a landmark's linearisation.
inline double valid_cost(const LmLin& L) {
  double c = 0;
  for (int t = 0; t < kNumLmTerms; ++t)
    if (L.valid[t]) c += L.cost[t];
  return c;
}

struct MargScratch {
  Mat69 Hxl = Mat69::Zero();
  Mat9 Hll = Mat9::Zero();
  Vec9 gl = Vec9::Zero();
};

struct HistEntry {
  std::int64_t id = -1;
  Pose T;
};

template <typename T>
T* alloc_array(std::size_t n, std::size_t* bytes) {
  T* p = new (std::nothrow) T[n];
  if (p) *bytes += n * sizeof(T);
  return p;
}

template <int N>
using MatN = Eigen::Matrix<double, N, N>;
template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

// Square-root form of a Gaussian in information form (H, g):
// 0.5 d^T H d + g^T d = 0.5 |A d + b|^2 - const, A = L^1/2 V^T, b = L^-1/2 V^T g.
template <int N>
void sqrt_form(const MatN<N>& H, const VecN<N>& g, double floor, MatN<N>* A, VecN<N>* b) {
  const MatN<N> Hs = 0.5 * (H + H.transpose());
  Eigen::SelfAdjointEigenSolver<MatN<N>> es(Hs);
  A->setZero();
  b->setZero();
  if (es.info() != Eigen::Success) return;
  const double lmax = es.eigenvalues()(N - 1);
  if (!(lmax > 0.0) || !std::isfinite(lmax)) return;
  for (int i = 0; i < N; ++i) {
    const double li = es.eigenvalues()(i);
    if (!(li > floor * lmax)) continue;
    const double sq = std::sqrt(li);
    A->row(i) = sq * es.eigenvectors().col(i).transpose();
    (*b)(i) = es.eigenvectors().col(i).dot(g) / sq;
  }
}

Mat6 gauge_A(const SolverParams& sp) {
  Mat6 A = Mat6::Zero();
  for (int k = 0; k < 3; ++k) {
    A(k, k) = 1.0 / sp.gauge_sigma_trans;
    A(3 + k, 3 + k) = 1.0 / sp.gauge_sigma_rot;
  }
  return A;
}

bool pose_ok(const Pose& T) {
  if (!T.allFinite()) return false;
  const double e = (T.R.transpose() * T.R - Mat3::Identity()).cwiseAbs().maxCoeff();
  return e < 1e-6 && T.R.determinant() > 0.0;
}

template <typename M>
double clamp_diag(const M& H, int i, const SolverParams& sp) {
  return std::fmin(std::fmax(H(i, i), sp.min_diagonal), sp.max_diagonal);
}

}  // namespace

// ----------------------------------------------------------------------------
// Free helpers (public: tests and the benchmark reuse them)
// ----------------------------------------------------------------------------

Vec9 quadric_local(const Quadric& q0, const Quadric& q) {
  Vec9 d;
  d.segment<3>(0) = so3::Log(q0.R.transpose() * q.R);
  d.segment<3>(3) = q.t - q0.t;
  d.segment<3>(6) = q.s - q0.s;
  return d;
}

void eval_pose_linear_prior(const Pose& T, const Pose& ref, const Mat6& A, const Vec6& b, Vec6* r, Mat6* J) {
  const Pose E = ref.inverse() * T;
  Vec6 d;
  d.head<3>() = E.t;
  const Vec3 phi = so3::Log(E.R);
  d.tail<3>() = phi;
  *r = A * d + b;
  if (J) {
    Mat6 M = Mat6::Zero();
    M.topLeftCorner<3, 3>() = E.R;
    M.bottomRightCorner<3, 3>() = so3::JrInv(phi);
    *J = A * M;
  }
}

void eval_quadric_linear_prior(const Quadric& q, const Quadric& ref, const Mat9& A, const Vec9& b, Vec9* r, Mat9* J) {
  const Vec9 d = quadric_local(ref, q);
  *r = A * d + b;
  if (J) {
    Mat9 M = Mat9::Identity();
    M.topLeftCorner<3, 3>() = so3::JrInv(d.head<3>());
    *J = A.lazyProduct(M);
  }
}

void eval_weak_prior(const Quadric& q, const Quadric& initial, const LandmarkPriors& pr, const SolverParams& sp,
                     Vec9* r, Mat9* J) {
  const Vec9 d = quadric_local(initial, q);
  r->setZero();
  if (J) J->setZero();
  if (!pr.use_orientation) {
    r->segment<3>(0) = d.segment<3>(0) / sp.weak_sigma_rot;
    if (J) J->block<3, 3>(0, 0) = so3::JrInv(d.segment<3>(0)) / sp.weak_sigma_rot;
  }
  if (!pr.use_centroid) {
    r->segment<3>(3) = d.segment<3>(3) / sp.weak_sigma_trans;
    if (J) J->block<3, 3>(3, 3) = Mat3::Identity() / sp.weak_sigma_trans;
  }
  if (!pr.use_size) {
    r->segment<3>(6) = d.segment<3>(6) / sp.weak_sigma_size;
    if (J) J->block<3, 3>(6, 6) = Mat3::Identity() / sp.weak_sigma_size;
  }
}

// ----------------------------------------------------------------------------
// Storage
// ----------------------------------------------------------------------------

struct Solver::Impl {
  KfSlot* kf = nullptr;            // kf_cap
  ObsData* obs = nullptr;          // kf_cap * kObsPerKf (slot-major)
  ObsLin* obs_lin[2] = {nullptr, nullptr};
  ObsMemo* obs_memo[2] = {nullptr, nullptr};  // online mode only (batch: nullptr)
  StateStamp<Pose>* kf_stamp[2] = {nullptr, nullptr};  // kf_cap, online mode only: the memo's pose records
  Mat69* obs_Hpl[2] = {nullptr, nullptr};     // batch mode only: H_pl per observation (online: in the memo)
  Mat69* obs_Zt = nullptr;         // Z^T per observation, Z = L^-1 H_lp (Hll = L L^T); transposed so
                                   // that Z's rows, the Schur kernels' operands, are contiguous
  PoseLin* pose_lin[2] = {nullptr, nullptr};  // by window position
  Vec6* dx_pose = nullptr;
  HistEntry* hist = nullptr;       // kHistory (online)
  int* lm_obs = nullptr;           // kLm * kf_cap: global observation index
  int* lm_obs_pos = nullptr;       // kLm * kf_cap: window position
  double* S = nullptr;             // n_max * n_max column-major (upper triangle used)
  double* rhs = nullptr;           // n_max
  double* chol_work = nullptr;     // n_max (dense::cholesky_upper's original diagonal)
  int n_max = 0;

  std::array<LmSlot, kLm> lm;
  std::array<LmLin, kLm> lm_lin[2];
  std::array<Vec9, kLm> lm_v;
  std::array<Vec9, kLm> lm_dx;
  std::array<Eigen::LLT<Mat9>, kLm> lm_llt;
  std::array<int, kLm> lm_obs_n{};
  /// linearize(): a landmark's box J_q^T J_q summed as upper triangles, from
  /// zero in observation order (the same sums as into L.H, which starts at zero)
  std::array<std::array<double, 45>, kLm> lm_Hbox;
  std::array<StateStamp<Quadric>, kLm> lm_stamp[2];  ///< the memo's quadric records (online mode)
  /// linearize(): the landmark's quadric at that linearisation is valid() (box_lin's validated)
  std::array<bool, kLm> lm_qvalid{};
  std::uint64_t stamp_seq = 0;  ///< the last StateStamp::stamp given (not reset, as obs_serial)
  std::array<MargScratch, kObsPerKf> marg;
  BoxLin box_scratch;  ///< one box evaluation where there is no memo (batch mode)
  StaticVector<int, kLm> active;
  int lin_cur = 0;
  int gated = 0;  ///< box terms kept off the poses by the chi^2 gate in the last linearize()
  std::uint64_t lm_seq = 0;
  std::uint64_t obs_serial = 0;  ///< the last ObsData::serial given (not reset: the memo outlives reset())

  ~Impl() {
    delete[] kf;
    delete[] obs;
    delete[] obs_lin[0];
    delete[] obs_lin[1];
    delete[] obs_Zt;
    delete[] obs_memo[0];
    delete[] obs_memo[1];
    delete[] kf_stamp[0];
    delete[] kf_stamp[1];
    delete[] obs_Hpl[0];
    delete[] obs_Hpl[1];
    delete[] pose_lin[0];
    delete[] pose_lin[1];
    delete[] dx_pose;
    delete[] hist;
    delete[] lm_obs;
    delete[] lm_obs_pos;
    delete[] S;
    delete[] rhs;
    delete[] chol_work;
  }
};

Solver::Solver() = default;
Solver::~Solver() { delete impl_; }

Status Solver::init(Mode mode, const SolverParams& sp, const FactorParams& fp, const Intrinsics& K) {
  initialized_ = false;
  delete impl_;
  impl_ = nullptr;
  allocated_bytes_ = 0;
  if (!intrinsics_valid(K)) return Status::kInvalidInput;
  if (sp.window_keyframes < 2 || sp.window_keyframes > static_cast<int>(cap::kWindowKeyframes))
    return Status::kInvalidInput;
  if (!(sp.gauge_sigma_rot > 0) || !(sp.gauge_sigma_trans > 0) || !(sp.weak_sigma_rot > 0) ||
      !(sp.weak_sigma_trans > 0) || !(sp.weak_sigma_size > 0) || !(sp.lambda_initial > 0) ||
      !(sp.lambda_max > sp.lambda_min) || sp.max_iterations_online < 0 || sp.max_iterations_batch < 0)
    return Status::kInvalidInput;
  // The correlation weight needs rho0 in [0, 1) (w > 0) and a finite angle.
  if (!(sp.box_corr_angle_deg >= 0) || !std::isfinite(sp.box_corr_angle_deg) || !(sp.box_corr_rho0 >= 0) ||
      !(sp.box_corr_rho0 < 1) || !(sp.box_corr_prior_pairs > 0) || !std::isfinite(sp.box_corr_prior_pairs))
    return Status::kInvalidInput;
  corr_num_ = sp.box_corr_rho0 * sp.box_corr_prior_pairs;
  corr_den_ = sp.box_corr_prior_pairs;
  mode_ = mode;
  sp_ = sp;
  fp_ = fp;
  K_ = K;
  kf_cap_ = mode == Mode::kOnline ? sp.window_keyframes : static_cast<int>(cap::kBatchKeyframes);

  Impl* im = new (std::nothrow) Impl;
  if (!im) return Status::kCapacityExceeded;
  allocated_bytes_ += sizeof(Impl);
  impl_ = im;
  const std::size_t nobs = static_cast<std::size_t>(kf_cap_) * kObsPerKf;
  im->n_max = 6 * kf_cap_;
  im->kf = alloc_array<KfSlot>(kf_cap_, &allocated_bytes_);
  im->obs = alloc_array<ObsData>(nobs, &allocated_bytes_);
  im->obs_lin[0] = alloc_array<ObsLin>(nobs, &allocated_bytes_);
  im->obs_lin[1] = alloc_array<ObsLin>(nobs, &allocated_bytes_);
  im->obs_Zt = alloc_array<Mat69>(nobs, &allocated_bytes_);
  // Batch solves once per call over up to 256 keyframes: a memo would hit
  // little and cost 2 x 16384 x sizeof(ObsMemo) (~25 MB).
  if (mode == Mode::kOnline) {
    im->obs_memo[0] = alloc_array<ObsMemo>(nobs, &allocated_bytes_);
    im->obs_memo[1] = alloc_array<ObsMemo>(nobs, &allocated_bytes_);
    im->kf_stamp[0] = alloc_array<StateStamp<Pose>>(kf_cap_, &allocated_bytes_);
    im->kf_stamp[1] = alloc_array<StateStamp<Pose>>(kf_cap_, &allocated_bytes_);
  } else {
    im->obs_Hpl[0] = alloc_array<Mat69>(nobs, &allocated_bytes_);
    im->obs_Hpl[1] = alloc_array<Mat69>(nobs, &allocated_bytes_);
  }
  im->pose_lin[0] = alloc_array<PoseLin>(kf_cap_, &allocated_bytes_);
  im->pose_lin[1] = alloc_array<PoseLin>(kf_cap_, &allocated_bytes_);
  im->dx_pose = alloc_array<Vec6>(kf_cap_, &allocated_bytes_);
  im->hist = alloc_array<HistEntry>(kHistory, &allocated_bytes_);
  im->lm_obs = alloc_array<int>(static_cast<std::size_t>(kLm) * kf_cap_, &allocated_bytes_);
  im->lm_obs_pos = alloc_array<int>(static_cast<std::size_t>(kLm) * kf_cap_, &allocated_bytes_);
  im->S = alloc_array<double>(static_cast<std::size_t>(im->n_max) * im->n_max, &allocated_bytes_);
  im->rhs = alloc_array<double>(im->n_max, &allocated_bytes_);
  im->chol_work = alloc_array<double>(im->n_max, &allocated_bytes_);
  if (!im->kf || !im->obs || !im->obs_lin[0] || !im->obs_lin[1] || !im->obs_Zt || (mode == Mode::kOnline ? (!im->obs_memo[0] || !im->obs_memo[1] || !im->kf_stamp[0] || !im->kf_stamp[1]) : (!im->obs_Hpl[0] || !im->obs_Hpl[1])) || !im->pose_lin[0] ||
      !im->pose_lin[1] || !im->dx_pose || !im->hist || !im->lm_obs || !im->lm_obs_pos || !im->S || !im->rhs || !im->chol_work) {
    delete impl_;
    impl_ = nullptr;
    allocated_bytes_ = 0;
    return Status::kCapacityExceeded;
  }
  initialized_ = true;
  reset();
  return Status::kOk;
}

void Solver::reset() {
  if (!impl_) return;
  n_kf_ = 0;
  head_ = 0;
  next_kf_id_ = 0;
  counters_ = SolverCounters{};
  corr_num_ = sp_.box_corr_rho0 * sp_.box_corr_prior_pairs;
  corr_den_ = sp_.box_corr_prior_pairs;
  for (int i = 0; i < kf_cap_; ++i) impl_->kf[i] = KfSlot{};
  for (int i = 0; i < kHistory; ++i) impl_->hist[i] = HistEntry{};
  for (auto& l : impl_->lm) l = LmSlot{};
  impl_->active.clear();
  impl_->lm_seq = 0;
}

int Solver::kf_slot(int k) const { return (head_ + k) % kf_cap_; }

int Solver::find_landmark(std::uint32_t id) const {
  if (!impl_) return -1;
  for (int i = 0; i < kLm; ++i)
    if (impl_->lm[i].used && impl_->lm[i].id == id) return i;
  return -1;
}

int Solver::num_landmarks() const {
  if (!impl_) return 0;
  int n = 0;
  for (const auto& l : impl_->lm) n += l.used ? 1 : 0;
  return n;
}

// ----------------------------------------------------------------------------
// Problem building
// ----------------------------------------------------------------------------

std::int64_t Solver::add_keyframe(std::int64_t t_ns, const Pose& T_w_c_initial, const Pose& odom_prev_cur,
                                  const Mat6& odom_sqrt_info) {
  if (!initialized_) return -1;
  const bool first = n_kf_ == 0;
  if (!pose_ok(T_w_c_initial) || (!first && (!pose_ok(odom_prev_cur) || !odom_sqrt_info.allFinite()))) {
    ++counters_.keyframes_refused;
    return -1;
  }
  if (n_kf_ == kf_cap_) {
    if (mode_ == Mode::kBatch) {
      ++counters_.keyframes_refused;
      return -1;
    }
    marginalize_oldest();
  }
  const int slot = kf_slot(n_kf_);
  KfSlot& s = impl_->kf[slot];
  s = KfSlot{};
  s.id = next_kf_id_++;
  s.t_ns = t_ns;
  s.T = T_w_c_initial;
  s.T_trial = T_w_c_initial;
  if (first) {
    s.has_prior = true;
    s.prior_ref = T_w_c_initial;
    s.prior_A = gauge_A(sp_);
    s.prior_b.setZero();
  } else {
    s.has_odom = true;
    s.odom = odom_prev_cur;
    s.odom_W = odom_sqrt_info;
  }
  ++n_kf_;
  ++counters_.keyframes_added;
  return s.id;
}

namespace {
void size_floor_init(const LandmarkPriors& pr, const SolverParams& sp, Quadric* q);  // with apply_size_floor
}  // namespace

Status Solver::add_landmark(std::uint32_t id, const Quadric& initial, const LandmarkPriors& priors) {
  if (!initialized_) return Status::kInvalidInput;
  if (find_landmark(id) >= 0 || !initial.valid() || !pose_ok(initial.pose())) {
    ++counters_.landmarks_refused;
    return Status::kInvalidInput;
  }
  const auto bad3 = [](const Vec3& v) { return !v.allFinite() || !(v.minCoeff() > 0.0); };
  if ((priors.use_size && (bad3(priors.size_sigma) || !priors.s_hat_sorted.allFinite() ||
                           !priors.s_class.allFinite() || priors.s_class.minCoeff() < 0.0)) ||
      (priors.use_orientation && (bad3(priors.rot_sigma) || !priors.R_alpha.allFinite())) ||
      (priors.use_centroid && (bad3(priors.centroid_sigma) || !priors.t_alpha.allFinite()))) {
    ++counters_.landmarks_refused;
    return Status::kInvalidInput;
  }
  int slot = -1;
  for (int i = 0; i < kLm && slot < 0; ++i)
    if (!impl_->lm[i].used) slot = i;
  if (slot < 0) {
    if (!sp_.prune_when_full || !prune_one()) {
      ++counters_.landmarks_refused;
      return Status::kCapacityExceeded;
    }
    for (int i = 0; i < kLm && slot < 0; ++i)
      if (!impl_->lm[i].used) slot = i;
    if (slot < 0) return Status::kCapacityExceeded;
  }
  LmSlot& l = impl_->lm[slot];
  l = LmSlot{};
  l.used = true;
  l.id = id;
  Quadric q0 = initial;
  size_floor_init(priors, sp_, &q0);
  l.q = q0;
  l.q_trial = q0;
  if (initial.is_box() && sp_.box_after_maturity) {
    l.box_when_mature = true;
    l.q.shape = l.q_trial.shape = QuadricShape::kEllipsoid;
  }
  l.initial = q0;
  l.pr = priors;
  l.added_seq = impl_->lm_seq++;
  ++counters_.landmarks_added;
  return Status::kOk;
}

bool Solver::prune_one() {
  // Weakest first: not seen in the window, fewest observations, oldest.
  int best = -1;
  for (int i = 0; i < kLm; ++i) {
    const LmSlot& l = impl_->lm[i];
    if (!l.used) continue;
    if (best < 0) {
      best = i;
      continue;
    }
    const LmSlot& b = impl_->lm[best];
    const int ia = l.window_obs > 0 ? 1 : 0, ib = b.window_obs > 0 ? 1 : 0;
    bool better = false;
    if (ia != ib) better = ia < ib;
    else if (l.n_obs_total != b.n_obs_total) better = l.n_obs_total < b.n_obs_total;
    else if (l.last_seen != b.last_seen) better = l.last_seen < b.last_seen;
    else better = l.added_seq < b.added_seq;
    if (better) best = i;
  }
  if (best < 0) return false;
  remove_landmark(impl_->lm[best].id);
  ++counters_.landmarks_pruned;
  return true;
}

Status Solver::remove_landmark(std::uint32_t id) {
  const int li = find_landmark(id);
  if (li < 0) return Status::kNotFound;
  for (int k = 0; k < n_kf_; ++k) {
    const int slot = kf_slot(k);
    KfSlot& s = impl_->kf[slot];
    ObsData* o = impl_->obs + static_cast<std::size_t>(slot) * kObsPerKf;
    int w = 0;
    for (int j = 0; j < s.n_obs; ++j)
      if (o[j].lm != li) o[w++] = o[j];
    s.n_obs = w;
  }
  impl_->lm[li] = LmSlot{};
  return Status::kOk;
}

namespace {
// Maturity of a landmark after an observation from camera centre `cam`.
/// The information weight of a new box of landmark l seen from camera centre
/// cam (SolverParams::box_corr_angle_deg), and cam becomes the landmark's
/// latest camera.
/// The angle (rad) at point p between the directions to camera centres a and
/// b; false when either lies on p.
bool view_angle(const Vec3& p, const Vec3& a_cam, const Vec3& b_cam, double* rad) {
  const Vec3 a = a_cam - p, b = b_cam - p;
  const double na = a.norm(), nb = b.norm();
  if (!(na > 1e-9) || !(nb > 1e-9)) return false;
  *rad = std::acos(std::fmax(-1.0, std::fmin(1.0, a.dot(b) / (na * nb))));
  return true;
}
/// exp(-dtheta / box_corr_angle_deg): the decay of the box-error correlation
/// with the change of view (SolverParams::box_corr_angle_deg > 0).
double correlation_decay(double rad, const SolverParams& sp) {
  return std::exp(-rad * (180.0 / M_PI) / sp.box_corr_angle_deg);
}
double correlation_weight(LmSlot& l, const Vec3& cam, double rho0, const SolverParams& sp) {
  double w = 1.0, rad = 0;
  if (sp.box_corr_angle_deg > 0 && l.last_kf >= 0 && view_angle(l.q.t, l.last_cam, cam, &rad)) {
    const double rho = rho0 * correlation_decay(rad, sp);
    w = (1.0 - rho) / (1.0 + rho);
  }
  l.last_cam = cam;
  return w;
}

// A centroid from depth, or parallax of mature_min_parallax_deg: what the
// maturity rule (with its view count) and landmark_is_constrained ask of a
// landmark's geometry.
inline bool centroid_or_parallax(const LmSlot& l, const SolverParams& sp) {
  return l.pr.use_centroid || l.parallax_rad * 180.0 / M_PI >= sp.mature_min_parallax_deg;
}

// Solver::landmark_constrained. Not the maturity rule: that one also waits
// for mature_min_observations views before a landmark may move poses, a guard
// for the trajectory; a landmark with depth or with parallax is determined by
// its views before that. Without either, a monocular landmark's range along
// its rays is where the size prior put it (or nowhere, without one).
inline bool landmark_is_constrained(const LmSlot& l, const SolverParams& sp) {
  return (centroid_or_parallax(l, sp) || l.depth_seen) && !l.ill_conditioned;
}

void update_maturity(LmSlot& l, const Vec3& cam, const SolverParams& sp) {
  if (!l.has_first_cam) {
    l.has_first_cam = true;
    l.first_cam = cam;
  } else {
    double rad = 0;
    if (view_angle(l.q.t, l.first_cam, cam, &rad)) l.parallax_rad = std::fmax(l.parallax_rad, rad);
  }
  if (!l.mature && !l.pr.hold_poses && static_cast<int>(l.n_obs_total) >= sp.mature_min_observations &&
      centroid_or_parallax(l, sp))
    l.mature = true;
  if (l.mature && l.box_when_mature) {
    l.box_when_mature = false;
    l.q.shape = l.q_trial.shape = l.marg_ref.shape = QuadricShape::kBox;
  }
}
// A step may not shrink a semi-axis of a landmark with a size prior below
// size_floor_ratio of its size reference: the log-normal prior already makes
// that costly; this makes it a guarantee. The trial is projected onto the
// bound (projected LM: that axis stops at the bound, the rest of the step is
// kept, and the cost test still decides). Rejecting the whole step instead
// raised the damping of the whole window and slowed every landmark (fr2_desk:
// 33 -> 37 landmarks). An axis below the bound at the current state (cur) may
// grow, not shrink.
//
// The reference of entry k (sorted / up-axis matching of the size prior) is
// the larger of the target s_hat and the class prior s_alpha alone. s_hat
// alone let a thin first view pull the floor down with the target (s_hat =
// p s_alpha + (1 - p) s_o): a short-arc chair at 0.22x and a couch at 0.24x
// of their class's half-extents (issue 12, target 4: none below 0.25x). The
// class prior alone was no better a reference either: where a view made s_hat
// larger than s_alpha (fr2_desk's cell phone 5, thin axis: s_hat 7.2 mm,
// s_alpha 4.0 mm) it lowered the floor, that landmark went thinner, and the
// run's later merges changed (34 -> 36 landmarks; the only floor event of
// that run). The larger of the two keeps both guarantees.
inline double size_floor_reference(const LandmarkPriors& pr, int k) {
  return std::fmax(pr.s_hat_sorted(k), pr.s_class(k));
}
void apply_size_floor(const LmSlot& l, const Quadric& cur, Quadric* trial, const SolverParams& sp) {
  if (!l.pr.use_size || !(sp.size_floor_ratio > 0.0)) return;
  const std::array<int, 3> perm = size_prior_permutation(trial->s, l.pr.size_up_axis);
  for (int k = 0; k < 3; ++k) {
    const int i = perm[static_cast<std::size_t>(k)];
    const double ref = size_floor_reference(l.pr, k);
    const double bound = std::fmin(sp.size_floor_ratio * ref, cur.s(i));
    if (trial->s(i) < bound) trial->s(i) = bound;
  }
}
// The initial estimate's axes raised to the floor (a monocular initialisation
// from a cut box, the depth span of a thin side), so that the floor holds for
// every landmark from its first solve, not only for the axes a step shrinks.
void size_floor_init(const LandmarkPriors& pr, const SolverParams& sp, Quadric* q) {
  if (!pr.use_size || !(sp.size_floor_ratio > 0.0)) return;
  const std::array<int, 3> perm = size_prior_permutation(q->s, pr.size_up_axis);
  for (int k = 0; k < 3; ++k) {
    const int i = perm[static_cast<std::size_t>(k)];
    q->s(i) = std::fmax(q->s(i), sp.size_floor_ratio * size_floor_reference(pr, k));
  }
}

// Moves a frozen landmark to the minimum of its own terms (defined below).
void settle_frozen(LmSlot& l, const SolverParams& sp, const Intrinsics& K, const FactorParams& fp);
// Adds a 9x9 information term (tangent at l.q) to the landmark's marginal prior.
void add_marginal(LmSlot& l, const Mat9& Ha, const Vec9& ga, const SolverParams& sp);
// Keeps a leaving keyframe's observation as a fixed-pose factor of its
// landmark (SolverParams::fixed_observations); false when that is off.
bool keep_fixed(LmSlot& l, const Pose& T, const ObsData& od, const SolverParams& sp, const Intrinsics& K,
                const FactorParams& fp);
}  // namespace

Status Solver::add_observation(std::int64_t keyframe, std::uint32_t landmark, const Box& measured,
                               const BoxMask& mask, const Vec3* centroid_c, double centroid_sigma,
                               const DepthMeasurement* depth) {
  if (!initialized_ || n_kf_ == 0) {
    ++counters_.observations_refused;
    return Status::kNotFound;
  }
  const std::int64_t oldest = impl_->kf[head_].id;
  if (keyframe < oldest || keyframe >= oldest + n_kf_) {
    ++counters_.observations_refused;
    return Status::kNotFound;
  }
  const int li = find_landmark(landmark);
  if (li < 0) {
    ++counters_.observations_refused;
    return Status::kNotFound;
  }
  if (!box_valid(measured) || mask.count() == 0 ||
      (centroid_c && (!centroid_c->allFinite() || !(centroid_sigma > 0.0) || !std::isfinite(centroid_sigma))) ||
      (depth && (!depth->ray.allFinite() || !(depth->ray.z() > 0.0) || !(depth->z > 0.0) || !std::isfinite(depth->z) ||
                 !(depth->sigma > 0.0) || !std::isfinite(depth->sigma)))) {
    ++counters_.observations_refused;
    return Status::kInvalidInput;
  }
  const int slot = kf_slot(static_cast<int>(keyframe - oldest));
  KfSlot& s = impl_->kf[slot];
  ObsData* o = impl_->obs + static_cast<std::size_t>(slot) * kObsPerKf;
  for (int j = 0; j < s.n_obs; ++j) {
    if (o[j].lm == li) {
      ++counters_.observations_refused;
      return Status::kInvalidInput;
    }
  }
  if (s.n_obs >= kObsPerKf) {
    ++counters_.observations_refused;
    return Status::kCapacityExceeded;
  }
  o[s.n_obs].lm = li;
  o[s.n_obs].serial = ++impl_->obs_serial;
  o[s.n_obs].z = measured;
  o[s.n_obs].mask = mask;
  o[s.n_obs].cm = CentroidMeas{};
  if (centroid_c) o[s.n_obs].cm = CentroidMeas{true, *centroid_c, centroid_sigma};
  LmSlot& l = impl_->lm[li];
  // A box landmark (a table, a desk) takes a depth term only with
  // FactorParams::depth_obs_boxes, and never while it is still solved as its
  // inscribed ellipsoid (box_after_maturity): the box centre's ray meets a
  // table's top where that ellipsoid's surface lies far behind (docs/SOLVER.md,
  // "Surface depth observations").
  o[s.n_obs].dm = DepthMeas{};
  if (depth && !l.box_when_mature && (fp_.depth_obs_boxes || !l.q.is_box())) o[s.n_obs].dm = DepthMeas{true, *depth};
  l.depth_seen = l.depth_seen || o[s.n_obs].cm.has || o[s.n_obs].dm.has;
  o[s.n_obs].w = correlation_weight(l, s.T.t, box_correlation(), sp_);
  l.prev_kf = l.last_kf;
  l.last_kf = keyframe;
  ++s.n_obs;
  ++l.n_obs_total;
  ++l.window_obs;
  if (keyframe > l.last_seen) l.last_seen = keyframe;
  update_maturity(l, s.T.t, sp_);
  ++counters_.observations_added;
  return Status::kOk;
}

// ----------------------------------------------------------------------------
// Marginalisation of the oldest window keyframe (online mode)
// ----------------------------------------------------------------------------

// Box factors of the oldest keyframe (slot s0) for its marginalisation: pose
// terms into H00/g0, the landmark blocks into im.marg, ok[j] when term j
// entered. With fixed_observations > 0 each one stays in the problem as a
// landmark-only factor at k0's final pose (re-linearised at every solve)
// instead of entering the marginal priors, so it takes no part in
// marginalising k0 either; the landmark's oldest fixed factor is folded into
// its marginal prior when the ring is full.
void Solver::marginal_box_terms(int s0, Mat6* H00, Vec6* g0, std::array<bool, kObsPerKf>* ok) {
  Impl& im = *impl_;
  const KfSlot& k0 = im.kf[s0];
  const ObsData* o = im.obs + static_cast<std::size_t>(s0) * kObsPerKf;
  for (int j = 0; j < k0.n_obs; ++j) {
    if (keep_fixed(im.lm[o[j].lm], k0.T, o[j], sp_, K_, fp_)) continue;
    const LmSlot& l = im.lm[o[j].lm];
    // The last accepted linearisation (buffer lin_cur) evaluated this box at
    // this very state: its memo entry hits.
    const BoxLin* e = nullptr;
    if (im.obs_memo[im.lin_cur]) {
      const int b = im.lin_cur;
      const std::uint64_t ps = restamp(k0.T, &im.kf_stamp[b][s0], &im.stamp_seq);
      const std::uint64_t qs = restamp(l.q, &im.lm_stamp[b][o[j].lm], &im.stamp_seq);
      e = box_lin_memo(k0.T, l.q, ps, qs, K_, o[j], fp_, im.obs_memo[b] + static_cast<std::size_t>(s0) * kObsPerKf + j,
                       false);
    } else if (box_lin(k0.T, l.q, K_, o[j], fp_, &im.box_scratch)) {
      e = &im.box_scratch;
    }
    (*ok)[j] = e != nullptr;
    if (!e) continue;
    MargScratch& m = im.marg[j];
    if (couples_pose(l, e->chi2, sp_, fp_)) {
      add_sym<6>(e->JxtJx, H00);
      *g0 += e->Jxtr;
      m.Hxl = e->JxtJq;
    } else {
      m.Hxl.setZero();  // the landmark is conditioned on the held pose
    }
    set_sym<9>(e->JqtJq, &m.Hll);
    m.gl = e->Jqtr;
  }
}

void Solver::marginalize_oldest() {
  Impl& im = *impl_;
  const int s0 = kf_slot(0);
  KfSlot& k0 = im.kf[s0];
  HistEntry& h = im.hist[static_cast<std::size_t>(k0.id % kHistory)];
  h.id = k0.id;
  h.T = k0.T;
  const bool have_next = n_kf_ >= 2;
  const int s1 = have_next ? kf_slot(1) : -1;
  ObsData* o = im.obs + static_cast<std::size_t>(s0) * kObsPerKf;

  bool new_prior_done = false;
  if (sp_.marginalize && have_next) {
    KfSlot& k1 = im.kf[s1];
    Mat6 H00 = Mat6::Zero(), H01 = Mat6::Zero(), H11 = Mat6::Zero();
    Vec6 g0 = Vec6::Zero(), g1 = Vec6::Zero();
    if (k0.has_prior) {
      Vec6 r;
      Mat6 J;
      eval_pose_linear_prior(k0.T, k0.prior_ref, k0.prior_A, k0.prior_b, &r, &J);
      H00.noalias() += J.transpose() * J;
      g0.noalias() += J.transpose() * r;
    }
    bool odom_ok = false;
    if (k1.has_odom) {
      OdometryEval e;
      if (eval_odometry(k0.T, k1.T, k1.odom, k1.odom_W, &e) == Status::kOk) {
        odom_ok = true;
        H00.noalias() += e.J_i.transpose() * e.J_i;
        H01.noalias() = e.J_i.transpose() * e.J_j;
        H11.noalias() = e.J_j.transpose() * e.J_j;
        g0.noalias() += e.J_i.transpose() * e.r;
        g1.noalias() = e.J_j.transpose() * e.r;
      }
    }
    std::array<bool, kObsPerKf> ok{};
    marginal_box_terms(s0, &H00, &g0, &ok);
    Eigen::LLT<Mat6> llt0(H00);
    if (llt0.info() == Eigen::Success && H00.allFinite()) {
      // New prior on k1 (conditional on the landmarks: cross terms dropped).
      Mat6 H1 = H11;
      Vec6 gg1 = g1;
      if (odom_ok) {
        const Mat6 X = llt0.solve(H01);
        H1.noalias() -= H01.transpose() * X;
        gg1.noalias() -= X.transpose() * g0;
      }
      Mat6 A;
      Vec6 b;
      sqrt_form<6>(H1, gg1, sp_.marginal_eig_floor, &A, &b);
      if (odom_ok && A.allFinite() && b.allFinite()) {
        k1.has_prior = true;
        k1.prior_ref = k1.T;
        k1.prior_A = A;
        k1.prior_b = b;
        new_prior_done = true;
      }
      const Vec6 v0 = llt0.solve(g0);
      for (int j = 0; j < k0.n_obs; ++j) {
        if (!ok[j]) continue;
        LmSlot& l = im.lm[o[j].lm];
        const MargScratch& m = im.marg[j];
        const Mat69 Xl = llt0.solve(m.Hxl);
        Mat9 Ha = m.Hll;
        Ha.noalias() -= m.Hxl.transpose().lazyProduct(Xl);
        Vec9 ga = m.gl;
        ga.noalias() -= m.Hxl.transpose() * v0;
        if (!Ha.allFinite() || !ga.allFinite()) continue;
        add_marginal(l, Ha, ga, sp_);
      }
    }
  }
  if (have_next) {
    KfSlot& k1 = im.kf[s1];
    if (!new_prior_done) {
      k1.has_prior = true;
      k1.prior_ref = k1.T;
      k1.prior_A = gauge_A(sp_);
      k1.prior_b.setZero();
    }
    k1.has_odom = false;
  }
  for (int j = 0; j < k0.n_obs; ++j) {
    LmSlot& l = im.lm[o[j].lm];
    if (--l.window_obs == 0 && (l.has_marg || l.n_fixed > 0)) settle_frozen(l, sp_, K_, fp_);
  }
  k0 = KfSlot{};
  head_ = (head_ + 1) % kf_cap_;
  --n_kf_;
  ++counters_.keyframes_marginalized;
}

namespace {
bool keep_fixed(LmSlot& l, const Pose& T, const ObsData& od, const SolverParams& sp, const Intrinsics& K,
                const FactorParams& fp) {
  if (!sp.marginalize || sp.fixed_observations <= 0) return false;
  const int cap_n = sp.fixed_observations < kFixed ? sp.fixed_observations : kFixed;
  if (l.n_fixed >= cap_n) {
    // Full: the oldest fixed factor goes into the marginal prior, linearised
    // at the landmark's current estimate (its pose is fixed: no Schur term).
    FixedObs& old = l.fixed[static_cast<std::size_t>(l.fixed_head)];
    BoxEval e;
    DepthObsEval de;
    const Status ds = depth_term(old.T, l.q, old.dm, old.w, fp, &de);
    if (eval_box(old.T, l.q, K, old.z, old.mask, fp, &e, old.w) == Status::kOk &&
        depth_ok_or_absent(ds)) {
      Mat9 Ha = e.J_q.transpose().lazyProduct(e.J_q);
      Vec9 ga = e.J_q.transpose() * e.r;
      CentroidObsEval ce;
      if (centroid_term(old.T, l.q, old.cm, old.w, fp, &ce)) {
        Ha.noalias() += ce.J_q.transpose().lazyProduct(ce.J_q);
        ga.noalias() += ce.J_q.transpose() * ce.r;
      }
      if (ds == Status::kOk) {
        Ha.noalias() += de.J_q.transpose().lazyProduct(de.J_q);
        ga.noalias() += de.J_q.transpose() * de.r;
      }
      if (Ha.allFinite() && ga.allFinite()) add_marginal(l, Ha, ga, sp);
    }
    l.fixed_head = (l.fixed_head + 1) % kFixed;
    --l.n_fixed;
  }
  FixedObs& f = l.fixed[static_cast<std::size_t>((l.fixed_head + l.n_fixed) % kFixed)];
  f.T = T;
  f.z = od.z;
  f.mask = od.mask;
  f.w = od.w;
  f.cm = od.cm;
  f.dm = od.dm;
  ++l.n_fixed;
  return true;
}

void add_marginal(LmSlot& l, const Mat9& Ha, const Vec9& ga, const SolverParams& sp) {
  if (!l.has_marg) {
    l.has_marg = true;
    l.marg_ref = l.q;
    l.marg_H = Ha;
    l.marg_g = ga;
  } else {
    // Express the new term (tangent at l.q) in the chart at marg_ref.
    const Vec9 d01 = quadric_local(l.marg_ref, l.q);
    Mat9 Minv = Mat9::Identity();
    Minv.topLeftCorner<3, 3>() = so3::Jr(d01.head<3>());
    const Mat9 Hc = Minv.transpose().lazyProduct(Ha).lazyProduct(Minv);
    const Vec9 gc = Minv.transpose() * ga;
    l.marg_H += Hc;
    l.marg_g += gc - Hc * d01;
  }
  sqrt_form<9>(l.marg_H, l.marg_g, sp.marginal_eig_floor, &l.marg_A, &l.marg_b);
}
}  // namespace

// ----------------------------------------------------------------------------
// Linearisation
// ----------------------------------------------------------------------------

namespace {

// H += J^T J and g += J^T r of one term (J with 9 columns; r a vector, or a
// scalar for a one-row J).
template <typename JT, typename R>
inline void add_normal(const Eigen::MatrixBase<JT>& J, const R& r, Mat9* H, Vec9* g) {
  H->noalias() += J.transpose().lazyProduct(J);
  g->noalias() += J.transpose() * r;
}

// The fixed-pose box factors of a landmark (SolverParams::fixed_observations)
// at q: one term, valid only when every one of them evaluates (so that costs
// of two states compare the same factors).
void fixed_obs_terms(const LmSlot& l, const Quadric& q, const Intrinsics& K, const FactorParams& fp, LmLin* L,
                     bool accumulate) {
  Mat9 H = Mat9::Zero();
  Vec9 g = Vec9::Zero();
  double c = 0;
  bool all = true;
  for (int k = 0; k < l.n_fixed && all; ++k) {
    const FixedObs& f = l.fixed[static_cast<std::size_t>((l.fixed_head + k) % kFixed)];
    BoxEval e;
    DepthObsEval de;
    const Status ds = depth_term(f.T, q, f.dm, f.w, fp, &de);
    all = eval_box(f.T, q, K, f.z, f.mask, fp, &e, f.w) == Status::kOk && depth_ok_or_absent(ds);
    if (!all) break;
    c += e.cost;
    if (accumulate) add_normal(e.J_q, e.r, &H, &g);
    CentroidObsEval ce;
    if (centroid_term(f.T, q, f.cm, f.w, fp, &ce)) {
      c += ce.cost;
      if (accumulate) add_normal(ce.J_q, ce.r, &H, &g);
    }
    if (ds == Status::kOk) {
      c += de.cost;
      if (accumulate) add_normal(de.J_q, de.r, &H, &g);
    }
  }
  if (all && std::isfinite(c) && H.allFinite() && g.allFinite()) {
    L->valid[kTermFixed] = true;
    L->cost[kTermFixed] = c;
    if (accumulate) {
      L->H += H;
      L->g += g;
    }
  }
}

// Prior terms of one landmark at q: costs/validity per term, and optionally
// the normal-equation contributions.
void landmark_terms(const LmSlot& l, const Quadric& q, const SolverParams& sp, const Intrinsics& K,
                    const FactorParams& fp, LmLin* L, bool accumulate) {
  for (int t = 0; t < kNumLmTerms; ++t) {
    L->cost[t] = 0;
    L->valid[t] = false;
  }
  // The prior Jacobians are zero outside one 3x3 block (columns c0..c0+2:
  // rotation 0, centroid 3, size 6), so only that block of J^T J and J^T r
  // is formed. Each of its entries is the same three-term sum Eigen's
  // 9x9 product formed, (u0 v0 + u1 v1) + u2 v2 (checked bit for bit on
  // x86-64 and aarch64); the entries outside the block were sums of zeros.
  const auto add3 = [&](int t, Status st, const Prior3Eval& e, int c0) {
    if (st != Status::kOk || !e.r.allFinite() || !e.J_q.allFinite()) return;
    L->valid[t] = true;
    L->cost[t] = e.cost;
    if (accumulate) {
      const auto B = e.J_q.middleCols<3>(c0);
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) L->H(c0 + i, c0 + j) += (B(0, i) * B(0, j) + B(1, i) * B(1, j)) + B(2, i) * B(2, j);
      for (int i = 0; i < 3; ++i) L->g(c0 + i) += (B(0, i) * e.r(0) + B(1, i) * e.r(1)) + B(2, i) * e.r(2);
    }
  };
  const auto add9 = [&](int t, const Vec9& r, const Mat9& J, bool diagonal) {
    if (!r.allFinite() || !J.allFinite()) return;
    L->valid[t] = true;
    L->cost[t] = 0.5 * r.squaredNorm();
    if (!accumulate) return;
    if (diagonal) {  // J diagonal: one non-zero term per entry of J^T J and J^T r
      for (int i = 0; i < 9; ++i) {
        if (J(i, i) == 0.0) continue;
        L->H(i, i) += J(i, i) * J(i, i);
        L->g(i) += J(i, i) * r(i);
      }
      return;
    }
    L->H.noalias() += J.transpose().lazyProduct(J);
    L->g.noalias() += J.transpose() * r;
  };
  if (l.pr.use_size) {
    Prior3Eval e;
    add3(kTermSize, eval_size_prior(q, l.pr.s_hat_sorted, l.pr.size_sigma, &e, l.pr.size_up_axis), e, 6);
  }
  if (l.pr.use_orientation) {
    Prior3Eval e;
    add3(kTermOrient, eval_orientation_prior(q, l.pr.R_alpha, l.pr.rot_sigma, &e), e, 0);
  }
  if (l.pr.use_centroid) {
    Prior3Eval e;
    add3(kTermCentroid, eval_centroid_prior(q, l.pr.t_alpha, l.pr.centroid_sigma, &e), e, 3);
  }
  if (!(l.pr.use_size && l.pr.use_orientation && l.pr.use_centroid)) {
    Vec9 r;
    Mat9 J;
    eval_weak_prior(q, l.initial, l.pr, sp, &r, &J);
    // Without the rotation block (JrInv / sigma) the weak prior's J is diagonal.
    add9(kTermWeak, r, J, l.pr.use_orientation);
  }
  if (l.has_marg) {
    Vec9 r;
    Mat9 J;
    eval_quadric_linear_prior(q, l.marg_ref, l.marg_A, l.marg_b, &r, &J);
    add9(kTermMarg, r, J, false);
  }
  if (l.n_fixed > 0) fixed_obs_terms(l, q, K, fp, L, accumulate);
}

void settle_frozen(LmSlot& l, const SolverParams& sp_, const Intrinsics& K, const FactorParams& fp) {
  // A landmark that just lost its last window observation is frozen: the
  // window solve no longer moves it. Its information is now its LLM priors
  // plus the marginal prior of its observations, so it is moved to the
  // minimum of those (a few Gauss-Newton steps on its 9x9 block, cost
  // non-increasing) instead of staying wherever the last window iteration
  // left it. Measured on the sparse 3rscan-like scenes (20 frames at 1 Hz):
  // landmarks seen in 2-3 frames froze unconverged and the online 3D IoU
  // stayed at 0.81x the batch's.
  LmLin L;
  for (int it = 0; it < sp_.frozen_settle_iterations; ++it) {
    L.H.setZero();
    L.g.setZero();
    landmark_terms(l, l.q, sp_, K, fp, &L, true);
    const double c0 = valid_cost(L);
    const Eigen::LLT<Mat9> llt(L.H);
    if (llt.info() != Eigen::Success) return;
    const Vec9 dx = -llt.solve(L.g);
    if (!dx.allFinite()) return;
    const Quadric qn = retract(l.q, dx);
    if (!qn.allFinite() || !qn.valid()) return;
    LmLin Ln;
    landmark_terms(l, qn, sp_, K, fp, &Ln, false);
    if (!(valid_cost(Ln) < c0)) return;
    l.q = qn;
    l.q_trial = qn;
    if (dx.cwiseAbs().maxCoeff() < sp_.step_tol) return;
  }
}

}  // namespace

void Solver::build_active() {
  Impl& im = *impl_;
  im.active.clear();
  for (int l = 0; l < kLm; ++l) im.lm_obs_n[l] = 0;
  for (int k = 0; k < n_kf_; ++k) {
    const int slot = kf_slot(k);
    const ObsData* o = im.obs + static_cast<std::size_t>(slot) * kObsPerKf;
    for (int j = 0; j < im.kf[slot].n_obs; ++j) {
      const int li = o[j].lm;
      const std::size_t idx = static_cast<std::size_t>(li) * kf_cap_ + im.lm_obs_n[li]++;
      im.lm_obs[idx] = slot * kObsPerKf + j;
      im.lm_obs_pos[idx] = k;
    }
  }
  for (int l = 0; l < kLm; ++l)  // lm_obs_n first: the slots (4 kB each) of unseen landmarks are not read
    if (im.lm_obs_n[l] > 0 && im.lm[l].used) im.active.push_back(l);
}

namespace {
// The prior (gauge or marginal) and odometry terms of keyframe s (window
// position k, previous keyframe prev and its PoseLin Pp when k > 0) into P
// and Pp, their costs added to *cost in that order.
void pose_terms(const KfSlot& s, const KfSlot* prev, bool trial, PoseLin* Pk, PoseLin* Pp, double* cost) {
  const Pose& T = trial ? s.T_trial : s.T;
  PoseLin& P = *Pk;
  if (s.has_prior) {
    Vec6 r;
    Mat6 J;
    eval_pose_linear_prior(T, s.prior_ref, s.prior_A, s.prior_b, &r, &J);
    if (r.allFinite() && J.allFinite()) {
      P.H.noalias() += J.transpose() * J;
      P.g.noalias() += J.transpose() * r;
      P.prior_cost = 0.5 * r.squaredNorm();
      P.prior_valid = true;
      *cost += P.prior_cost;
    }
  }
  if (s.has_odom && prev) {
    OdometryEval e;
    if (eval_odometry(trial ? prev->T_trial : prev->T, T, s.odom, s.odom_W, &e) == Status::kOk) {
      Pp->H.noalias() += e.J_i.transpose() * e.J_i;
      Pp->g.noalias() += e.J_i.transpose() * e.r;
      P.H.noalias() += e.J_j.transpose() * e.J_j;
      P.g.noalias() += e.J_j.transpose() * e.r;
      P.H_prev.noalias() = e.J_j.transpose() * e.J_i;
      P.odom_cost = e.cost;
      P.odom_valid = true;
      *cost += e.cost;
    }
  }
}
}  // namespace

double Solver::linearize(int b, bool trial) {
  Impl& im = *impl_;
  PoseLin* PL = im.pose_lin[b];
  ObsLin* OL = im.obs_lin[b];
  for (int k = 0; k < n_kf_; ++k) PL[k] = PoseLin{};
  for (int a : im.active) {
    LmLin& L = im.lm_lin[b][a];
    L.H.setZero();
    L.g.setZero();
    im.lm_Hbox[a].fill(0.0);
    // Every observation in the window is of an active landmark (build_active).
    const Quadric& q = trial ? im.lm[a].q_trial : im.lm[a].q;
    if (im.obs_memo[b]) restamp(q, &im.lm_stamp[b][a], &im.stamp_seq);
    im.lm_qvalid[a] = q.valid();
  }
  double cost = 0;
  im.gated = 0;
  for (int k = 0; k < n_kf_; ++k) {
    const int slot = kf_slot(k);
    const KfSlot& s = im.kf[slot];
    const Pose& T = trial ? s.T_trial : s.T;
    PoseLin& P = PL[k];
    pose_terms(s, k > 0 ? &im.kf[kf_slot(k - 1)] : nullptr, trial, &P, k > 0 ? &PL[k - 1] : nullptr, &cost);
    const ObsData* o = im.obs + static_cast<std::size_t>(slot) * kObsPerKf;
    ObsLin* ol = OL + static_cast<std::size_t>(slot) * kObsPerKf;
    const std::uint64_t ps = im.obs_memo[b] ? restamp(T, &im.kf_stamp[b][slot], &im.stamp_seq) : 0;
    // eval_box's input tests of the pose, once for all its boxes (K: init())
    const bool pose_checked = T.allFinite() && is_rotation(T.R);
    for (int j = 0; j < s.n_obs; ++j) {
      const LmSlot& l = im.lm[o[j].lm];
      const Quadric& q = trial ? l.q_trial : l.q;
      ol[j].valid = false;
      ol[j].cost = 0;
      ol[j].H_pl = nullptr;
      const BoxLin* ep = nullptr;
      const bool validated = pose_checked && im.lm_qvalid[o[j].lm];
      if (im.obs_memo[b]) {
        ep = box_lin_memo(T, q, ps, im.lm_stamp[b][o[j].lm].stamp, K_, o[j], fp_,
                          im.obs_memo[b] + static_cast<std::size_t>(slot) * kObsPerKf + j, validated);
      } else if (box_lin(T, q, K_, o[j], fp_, &im.box_scratch, validated)) {
        ep = &im.box_scratch;
      }
      if (!ep) continue;
      const BoxLin& e = *ep;
      LmLin& L = im.lm_lin[b][o[j].lm];
      // Immature landmarks and chi^2-gated boxes refine the landmark only:
      // their pose Jacobian is left out of the normal equations, so they
      // cannot move the camera (SolverParams maturity, FactorParams gate).
      if (couples_pose(l, e.chi2, sp_, fp_)) {
        add_sym<6>(e.JxtJx, &P.H);
        P.g += e.Jxtr;
        if (im.obs_Hpl[b]) {
          Mat69& H = im.obs_Hpl[b][static_cast<std::size_t>(slot) * kObsPerKf + j];
          H = e.JxtJq;  // box_scratch is reused: batch mode keeps a copy
          ol[j].H_pl = &H;
        } else {
          ol[j].H_pl = &e.JxtJq;  // the memo entry, unchanged until this buffer's next linearize()
        }
      } else {
        if (acts_on_poses(l, sp_)) ++im.gated;
      }
      add_upper<9>(e.JqtJq, im.lm_Hbox[o[j].lm].data());
      L.g += e.Jqtr;
      ol[j].cost = e.cost;
      ol[j].valid = true;
      cost += e.cost;
    }
  }
  for (int a : im.active) {
    LmLin& L = im.lm_lin[b][a];
    const LmSlot& l = im.lm[a];
    // L.H is zero here: its box part is the upper triangle summed in the same order.
    set_sym<9>(im.lm_Hbox[a].data(), &L.H);
    landmark_terms(l, trial ? l.q_trial : l.q, sp_, K_, fp_, &L, true);
    cost += valid_cost(L);
  }
  return cost;
}

double Solver::delta_cost(int bn, int bo) const {
  const Impl& im = *impl_;
  double d = 0;
  for (int k = 0; k < n_kf_; ++k) {
    const PoseLin& N = im.pose_lin[bn][k];
    const PoseLin& O = im.pose_lin[bo][k];
    if (N.prior_valid && O.prior_valid) d += N.prior_cost - O.prior_cost;
    if (N.odom_valid && O.odom_valid) d += N.odom_cost - O.odom_cost;
    const int slot = kf_slot(k);
    const std::size_t base = static_cast<std::size_t>(slot) * kObsPerKf;
    for (int j = 0; j < im.kf[slot].n_obs; ++j) {
      const ObsLin& n = im.obs_lin[bn][base + j];
      const ObsLin& o = im.obs_lin[bo][base + j];
      if (n.valid && o.valid) d += n.cost - o.cost;
    }
  }
  for (int a : im.active) {
    const LmLin& N = im.lm_lin[bn][a];
    const LmLin& O = im.lm_lin[bo][a];
    for (int t = 0; t < kNumLmTerms; ++t)
      if (N.valid[t] && O.valid[t]) d += N.cost[t] - O.cost[t];
  }
  return d;
}

// ----------------------------------------------------------------------------
// Damped linear solve: Schur complement on landmarks + dense Cholesky
// ----------------------------------------------------------------------------

bool Solver::solve_step(double lambda, double* pred) {
  Impl& im = *impl_;
  const int b = im.lin_cur;
  const int n = 6 * n_kf_;
  const int ld = im.n_max;
  const PoseLin* PL = im.pose_lin[b];
  const ObsLin* OL = im.obs_lin[b];
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> S(im.S, n, n, Eigen::OuterStride<>(ld));
  Eigen::Map<Eigen::VectorXd> rhs(im.rhs, n);

  const auto forward_zt = dense::kernels().forward_zt;
  // Landmark blocks: damp, factorise Hll = L L^T, Z = L^-1 H_lp per
  // observation, w = L^-1 g_l, so that H_pl Hll^-1 H_lp' = Z^T Z'.
  for (int a : im.active) {
    const LmLin& L = im.lm_lin[b][a];
    Mat9 Hd = L.H;
    for (int i = 0; i < 9; ++i) Hd(i, i) += lambda * clamp_diag(L.H, i, sp_);
    Eigen::LLT<Mat9>& llt = im.lm_llt[a];
    llt.compute(Hd);
    if (llt.info() != Eigen::Success || !llt.matrixLLT().allFinite()) return false;
    im.lm_v[a] = llt.matrixL().solve(L.g);
    // Z = L^-1 H_lp by forward substitution with the reciprocal pivots: for
    // a 9x6 right-hand side Eigen's generic blocked triangular solver was
    // 4 % of a frame (perf, objslam-bench-system).
    const Mat9& Lm = llt.matrixLLT();  // lower triangle holds L
    Vec9 inv_diag;
    for (int r = 0; r < 9; ++r) inv_diag(r) = 1.0 / Lm(r, r);
    const std::size_t base = static_cast<std::size_t>(a) * kf_cap_;
    for (int e = 0; e < im.lm_obs_n[a]; ++e) {
      const int gi = im.lm_obs[base + e];
      Mat69& Zt = im.obs_Zt[gi];  // column r of Z^T is row r of Z
      if (!OL[gi].H_pl) {
        Zt.setZero();  // what the substitution forms from a zero block
        continue;
      }
      // (kernels.hpp: the operations of Zt = H_pl; Zt.col(r) -= Lm(r, k) * Zt.col(k) for k < r;
      // Zt.col(r) *= inv_diag(r), element by element)
      forward_zt(Lm.data(), inv_diag.data(), OL[gi].H_pl->data(), Zt.data());
    }
  }
  // Reduced pose system (upper triangle).
  for (int c = 0; c < n; ++c) S.col(c).head(c + 1).setZero();
  for (int k = 0; k < n_kf_; ++k) {
    Mat6 Hd = PL[k].H;
    for (int i = 0; i < 6; ++i) Hd(i, i) += lambda * clamp_diag(PL[k].H, i, sp_);
    S.block<6, 6>(6 * k, 6 * k) = Hd;
    if (k > 0) S.block<6, 6>(6 * (k - 1), 6 * k) = PL[k].H_prev.transpose();
    rhs.segment<6>(6 * k) = -PL[k].g;
  }
  const auto schur_pair = dense::kernels().schur_pair;
  for (int a : im.active) {
    const std::size_t base = static_cast<std::size_t>(a) * kf_cap_;
    const int m = im.lm_obs_n[a];
    for (int ea = 0; ea < m; ++ea) {
      // S_ba -= Z_b^T Z_a for every pair of this landmark's observations
      // (S = H_pp - H_pl Hll^-1 H_lp), on the stored Z^T (kernels.hpp).
      const int ga = im.lm_obs[base + ea];
      const int pa = im.lm_obs_pos[base + ea];
      const Mat69& Za = im.obs_Zt[ga];
      rhs.segment<6>(6 * pa).noalias() += Za * im.lm_v[a];
      for (int eb = 0; eb <= ea; ++eb) {
        const int gb = im.lm_obs[base + eb];
        const int pb = im.lm_obs_pos[base + eb];
        schur_pair(im.obs_Zt[gb].data(), Za.data(), im.S + static_cast<std::ptrdiff_t>(6 * pa) * ld + 6 * pb, ld);
      }
    }
  }
  if (!dense::cholesky_upper(im.S, n, ld, im.chol_work)) return false;
  dense::cholesky_solve_upper(im.S, n, ld, im.rhs);
  if (!rhs.allFinite()) return false;

  // Back-substitution and predicted decrease 0.5 dx^T (lambda D dx - g).
  double pr = 0;
  for (int k = 0; k < n_kf_; ++k) {
    const Vec6 dp = rhs.segment<6>(6 * k);
    im.dx_pose[k] = dp;
    for (int i = 0; i < 6; ++i) pr += dp(i) * (lambda * clamp_diag(PL[k].H, i, sp_) * dp(i) - PL[k].g(i));
  }
  for (int a : im.active) {
    const LmLin& L = im.lm_lin[b][a];
    // dl = -Hll^-1 (g_l + sum H_lp dp) = -L^-T (w + sum Z dp)
    Vec9 dl = im.lm_v[a];
    const std::size_t base = static_cast<std::size_t>(a) * kf_cap_;
    for (int e = 0; e < im.lm_obs_n[a]; ++e)
      dl.noalias() += im.obs_Zt[im.lm_obs[base + e]].transpose() * im.dx_pose[im.lm_obs_pos[base + e]];
    im.lm_llt[a].matrixU().solveInPlace(dl);
    dl = -dl;
    im.lm_dx[a] = dl;
    for (int i = 0; i < 9; ++i) pr += dl(i) * (lambda * clamp_diag(L.H, i, sp_) * dl(i) - L.g(i));
  }
  *pred = 0.5 * pr;
  return std::isfinite(pr);
}

// Half the Newton decrement, 0.5 g^T M^-1 g, of the current linearisation's
// gradient g under the factorised matrix M of the previous solve_step (its
// landmark factors L, Z^T and the reduced factor U in S are still in place).
// By block elimination g^T M^-1 g = sum_l |w_l|^2 + |U^-T r|^2 with
// w_l = L_l^-1 g_l and r = g_p - sum Z^T w: one forward substitution, no
// Schur product, about 3 % of a solve_step. It is the decrease a step with
// that matrix predicts; used to stop without a new solve (optimize()).
double Solver::stale_decrement() const {
  const Impl& im = *impl_;
  const int b = im.lin_cur;
  const int n = 6 * n_kf_;
  const int ld = im.n_max;
  const PoseLin* PL = im.pose_lin[b];
  double r[6 * cap::kWindowKeyframes];
  if (n > static_cast<int>(sizeof(r) / sizeof(r[0]))) return std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_kf_; ++k)
    for (int i = 0; i < 6; ++i) r[6 * k + i] = PL[k].g(i);
  double sum = 0;
  for (int a : im.active) {
    const Vec9 w = im.lm_llt[a].matrixL().solve(im.lm_lin[b][a].g);
    sum += w.squaredNorm();
    const std::size_t base = static_cast<std::size_t>(a) * kf_cap_;
    for (int e = 0; e < im.lm_obs_n[a]; ++e) {
      const Vec6 zw = im.obs_Zt[im.lm_obs[base + e]] * w;
      const int p = im.lm_obs_pos[base + e];
      for (int i = 0; i < 6; ++i) r[6 * p + i] -= zw(i);
    }
  }
  // |U^-T r|^2 (U^T y = r, forward)
  for (int i = 0; i < n; ++i) {
    const double* ci = im.S + static_cast<std::ptrdiff_t>(i) * ld;
    double s = r[i];
    for (int k = 0; k < i; ++k) s -= ci[k] * r[k];
    r[i] = s / ci[i];
    sum += r[i] * r[i];
  }
  return 0.5 * sum;
}

// ----------------------------------------------------------------------------
// LM loop
// ----------------------------------------------------------------------------

// The window's active set, trial state = state, and the problem's size in rep.
void Solver::begin_solve(SolveReport* rep) {
  Impl& im = *impl_;
  build_active();
  for (int k = 0; k < n_kf_; ++k) {
    KfSlot& s = im.kf[kf_slot(k)];
    s.T_trial = s.T;
  }
  for (int a : im.active) im.lm[a].q_trial = im.lm[a].q;
  rep->poses = n_kf_;
  rep->landmarks = static_cast<int>(im.active.size());
  for (int a : im.active) rep->observations += im.lm_obs_n[a];
}

// Ill-conditioned landmarks (undamped information, Cholesky pivot ratio).
void Solver::report_ill_conditioned(SolveReport* rep) {
  Impl& im = *impl_;
  for (int a : im.active) {
    const Eigen::LLT<Mat9> llt(im.lm_lin[im.lin_cur][a].H);
    bool bad = llt.info() != Eigen::Success;
    if (!bad) {
      const Vec9 d = llt.matrixLLT().diagonal().cwiseAbs2();
      bad = !(d.minCoeff() * sp_.ill_conditioned_ratio > d.maxCoeff());
    }
    im.lm[a].ill_conditioned = bad;
    if (bad) {
      ++rep->ill_conditioned_total;
      rep->ill_conditioned.push_back(im.lm[a].id);
    }
  }
}

// The trial state x (+) dx of the last solve_step. False if a pose is not
// finite or a quadric not valid; *max_step: largest tangent component.
bool Solver::form_trial(double* max_step) {
  Impl& im = *impl_;
  bool finite = true;
  for (int k = 0; k < n_kf_ && finite; ++k) {
    KfSlot& s = im.kf[kf_slot(k)];
    const Vec6& dp = im.dx_pose[k];
    *max_step = std::fmax(*max_step, dp.cwiseAbs().maxCoeff());
    s.T_trial = se3::retract(s.T, dp);
    finite = s.T_trial.allFinite();
  }
  for (int a : im.active) {
    if (!finite) break;
    LmSlot& l = im.lm[a];
    *max_step = std::fmax(*max_step, im.lm_dx[a].cwiseAbs().maxCoeff());
    l.q_trial = retract(l.q, im.lm_dx[a]);
    apply_size_floor(l, l.q, &l.q_trial, sp_);
    finite = l.q_trial.allFinite() && l.q_trial.valid();
  }
  return finite;
}

// The trial state becomes the state; its linearisation (buffer bt) the current one.
void Solver::accept_trial(int bt) {
  Impl& im = *impl_;
  for (int k = 0; k < n_kf_; ++k) {
    KfSlot& s = im.kf[kf_slot(k)];
    s.T = s.T_trial;
  }
  for (int a : im.active) im.lm[a].q = im.lm[a].q_trial;
  im.lin_cur = bt;
}

// Gated boxes, immature landmarks and the terms dropped at the final state.
void Solver::report_final_state(SolveReport* rep) const {
  const Impl& im = *impl_;
  rep->pose_gated_observations = im.gated;
  for (int a : im.active) rep->immature_landmarks += im.lm[a].mature ? 0 : 1;
  for (int k = 0; k < n_kf_; ++k) {
    const int slot = kf_slot(k);
    const KfSlot& s = im.kf[slot];
    const PoseLin& P = im.pose_lin[im.lin_cur][k];
    if (s.has_odom && !P.odom_valid) ++rep->dropped_terms;
    for (int j = 0; j < s.n_obs; ++j)
      if (!im.obs_lin[im.lin_cur][static_cast<std::size_t>(slot) * kObsPerKf + j].valid) ++rep->dropped_terms;
  }
  for (int a : im.active) {
    const LmSlot& l = im.lm[a];
    const LmLin& L = im.lm_lin[im.lin_cur][a];
    if (l.pr.use_size && !L.valid[kTermSize]) ++rep->dropped_terms;
    if (l.pr.use_orientation && !L.valid[kTermOrient]) ++rep->dropped_terms;
    if (l.pr.use_centroid && !L.valid[kTermCentroid]) ++rep->dropped_terms;
  }
}

// Levenberg-Marquardt (Nielsen's damping update). Besides relative_cost_tol
// on an accepted step, step_tol, the iteration cap, lambda_max and the
// optional time budget, three rules stop a call (SolveReport says which):
// (a) a step the model predicts to lower the cost by less than the relative
//     tolerance is not evaluated: had it been taken, the loop would stop on
//     relative_cost_tol right after it. Only while no rejection is pending,
//     where the prediction is the Gauss-Newton one, not shortened by raised
//     damping. Measured (objslam-bench-solver, 2000 frames): the typical
//     frame took two accepted steps, the second lowering the cost by 4e-7
//     relative (median; tolerance 1e-6), its trial linearisation a third of
//     the frame's box evaluations.
// (b) the same test after an accepted step without the next solve: the new
//     gradient under the matrix just factorised (stale_decrement). On 4352
//     such points its ratio to the next solve's own prediction had median
//     0.994 (p5 0.96) and gave the same decision at 4345, the 7 others
//     within a factor 1.8 of the tolerance. It skips the typical frame's
//     second Schur reduction and Cholesky.
// (c) a rejected step whose model promised less than stall_factor times the
//     tolerance (SolverParams::stall_factor): 1.3 % of frames had spent four
//     more rejected steps there, the p99 frames.
SolveReport Solver::optimize() {
  SolveReport rep;
  if (!initialized_ || n_kf_ == 0) {
    rep.status = Status::kNotFound;
    return rep;
  }
  Impl& im = *impl_;
  ++counters_.solves;
  begin_solve(&rep);
  double cost = linearize(im.lin_cur, false);
  rep.initial_cost = cost;
  rep.cost_history.push_back(cost);

  report_ill_conditioned(&rep);

  const int max_it = mode_ == Mode::kOnline ? sp_.max_iterations_online : sp_.max_iterations_batch;
  const bool budget = sp_.time_budget_ns > 0 && sp_.clock_ns != nullptr;
  const std::int64_t t_start = budget ? sp_.clock_ns() : 0;
  double lambda = sp_.lambda_initial;
  double nu = 2.0;
  bool any_solved = false;
  const auto raise = [&]() {
    lambda *= nu;
    nu *= 2.0;
  };
  for (int it = 0; it < max_it; ++it) {
    ++rep.iterations;
    double pred = 0;
    if (!solve_step(lambda, &pred)) {
      ++rep.failed_factorizations;
      raise();
      if (lambda > sp_.lambda_max) break;
      continue;
    }
    any_solved = true;
    if (nu == 2.0 && pred >= 0.0 && pred <= sp_.relative_cost_tol * std::fabs(cost)) {  // (a)
      rep.converged = true;
      rep.predicted_stop = true;
      break;
    }
    double max_step = 0;
    const bool finite = form_trial(&max_step);
    if (finite && max_step < sp_.step_tol) {
      rep.converged = true;
      break;
    }
    bool accepted = false;
    if (finite) {
      const int bt = 1 - im.lin_cur;
      const double new_cost = linearize(bt, true);
      const double d = delta_cost(bt, im.lin_cur);
      if (std::isfinite(new_cost) && std::isfinite(d) && d < 0.0) {
        accepted = true;
        accept_trial(bt);
        ++rep.accepted_steps;
        rep.cost_history.push_back(new_cost);
        const double rho = pred > 0.0 ? -d / pred : 0.0;
        const double f = 1.0 - std::pow(2.0 * rho - 1.0, 3);
        lambda = std::fmax(sp_.lambda_min, lambda * std::fmax(1.0 / 3.0, f));
        nu = 2.0;
        const double prev = cost;
        cost = new_cost;
        if (-d <= sp_.relative_cost_tol * std::fabs(prev)) {
          rep.converged = true;
          break;
        }
        if (stale_decrement() <= sp_.relative_cost_tol * std::fabs(cost)) {  // (b)
          rep.converged = true;
          rep.predicted_stop = true;
          break;
        }
      }
    }
    if (!accepted) {
      ++rep.rejected_steps;
      if (finite && pred >= 0.0 && pred <= sp_.stall_factor * sp_.relative_cost_tol * std::fabs(cost)) {  // (c)
        rep.stalled = true;
        break;
      }
      raise();
      if (lambda > sp_.lambda_max) break;
    }
    if (budget && sp_.clock_ns() - t_start >= sp_.time_budget_ns) {
      rep.time_budget_hit = true;
      break;
    }
  }
  rep.final_cost = cost;
  rep.final_lambda = lambda;
  if (!any_solved && rep.failed_factorizations > 0) rep.status = Status::kIllConditioned;
  report_final_state(&rep);
  update_correlation();
  counters_.rejected_steps += static_cast<std::uint64_t>(rep.rejected_steps);
  counters_.failed_factorizations += static_cast<std::uint64_t>(rep.failed_factorizations);
  return rep;
}

double Solver::window_cost(const Pose* poses, const Quadric* quadrics) const {
  if (!impl_) return 0;
  const Impl& im = *impl_;
  double cost = 0;
  const auto P = [&](int k) -> const Pose& { return poses ? poses[k] : im.kf[kf_slot(k)].T; };
  const auto Q = [&](int li) -> const Quadric& { return quadrics ? quadrics[li] : im.lm[li].q; };
  for (int k = 0; k < n_kf_; ++k) {
    const int slot = kf_slot(k);
    const KfSlot& s = im.kf[slot];
    if (s.has_prior) {
      Vec6 r;
      eval_pose_linear_prior(P(k), s.prior_ref, s.prior_A, s.prior_b, &r, nullptr);
      if (r.allFinite()) cost += 0.5 * r.squaredNorm();
    }
    if (s.has_odom && k > 0) {
      OdometryEval e;
      if (eval_odometry(P(k - 1), P(k), s.odom, s.odom_W, &e) == Status::kOk) cost += e.cost;
    }
    const ObsData* o = im.obs + static_cast<std::size_t>(slot) * kObsPerKf;
    for (int j = 0; j < s.n_obs; ++j) {
      double c = 0;
      if (obs_cost(P(k), Q(o[j].lm), K_, o[j].z, o[j].mask, o[j].w, o[j].cm, o[j].dm, fp_, &c)) cost += c;
    }
  }
  for (int a = 0; a < kLm; ++a) {
    const LmSlot& l = im.lm[a];
    if (!l.used || l.window_obs <= 0) continue;
    LmLin L;
    landmark_terms(l, Q(a), sp_, K_, fp_, &L, false);
    cost += valid_cost(L);
  }
  return cost;
}

// ----------------------------------------------------------------------------
// Views
// ----------------------------------------------------------------------------

bool Solver::window_keyframe(int k, KeyframeView* out) const {
  if (!impl_ || k < 0 || k >= n_kf_ || !out) return false;
  const KfSlot& s = impl_->kf[kf_slot(k)];
  out->id = s.id;
  out->t_ns = s.t_ns;
  out->T = s.T;
  out->has_odom = s.has_odom;
  out->odom = s.odom;
  out->odom_sqrt_info = s.odom_W;
  out->has_prior = s.has_prior;
  out->prior_ref = s.prior_ref;
  out->prior_A = s.prior_A;
  out->prior_b = s.prior_b;
  out->num_obs = s.n_obs;
  return true;
}

bool Solver::window_observation(int k, int j, ObservationView* out) const {
  if (!impl_ || k < 0 || k >= n_kf_ || !out) return false;
  const int slot = kf_slot(k);
  if (j < 0 || j >= impl_->kf[slot].n_obs) return false;
  const ObsData& o = impl_->obs[static_cast<std::size_t>(slot) * kObsPerKf + j];
  out->landmark = impl_->lm[o.lm].id;
  out->box = o.z;
  out->mask = o.mask;
  out->weight = o.w;
  out->has_centroid = o.cm.has;
  out->centroid_c = o.cm.c;
  out->centroid_sigma = o.cm.sigma;
  out->has_depth = o.dm.has;
  out->depth = o.dm.m;
  return true;
}

bool Solver::landmark_view(int slot, LandmarkView* out) const {
  if (!impl_ || slot < 0 || slot >= kLm || !out || !impl_->lm[slot].used) return false;
  const LmSlot& l = impl_->lm[slot];
  out->id = l.id;
  out->q = l.q;
  out->initial = l.initial;
  out->priors = l.pr;
  out->has_marginal = l.has_marg;
  out->marginal_ref = l.marg_ref;
  out->marginal_A = l.marg_A;
  out->marginal_b = l.marg_b;
  out->mature = l.mature;
  out->parallax_deg = l.parallax_rad * 180.0 / M_PI;
  out->fixed_obs = l.n_fixed;
  int n = 0;
  for (int k = 0; k < n_kf_; ++k) {
    const int s = kf_slot(k);
    for (int j = 0; j < impl_->kf[s].n_obs; ++j) n += impl_->obs[static_cast<std::size_t>(s) * kObsPerKf + j].lm == slot;
  }
  out->window_obs = n;
  return true;
}

bool Solver::landmark_mature(std::uint32_t id) const {
  const int li = impl_ ? find_landmark(id) : -1;
  return li >= 0 && impl_->lm[li].mature;
}

bool Solver::landmark_constrained(std::uint32_t id) const {
  const int li = impl_ ? find_landmark(id) : -1;
  return li >= 0 && landmark_is_constrained(impl_->lm[li], sp_);
}

double Solver::box_correlation() const {
  if (!(corr_den_ > 0)) return sp_.box_corr_rho0;
  // At most 0.95: a weight >= 0.026 keeps every box in the problem.
  return std::fmax(0.0, std::fmin(0.95, corr_num_ / corr_den_));
}

namespace {
/// Whitened residual (measured - predicted) / sigma of one box before any
/// kernel, masked sides 0; false if the box does not project.
bool raw_residual(const Pose& T, const Quadric& q, const Intrinsics& K, const ObsData& o, const FactorParams& fp,
                  Vec4* r) {
  Box b;
  if (predict_box(T, q, K, &b) != Status::kOk) return false;
  const Vec4 sigma = box_side_sigma(o.z, fp);
  for (int k = 0; k < 4; ++k) (*r)(k) = o.mask.use[static_cast<std::size_t>(k)] ? (o.z(k) - b(k)) / sigma(k) : 0.0;
  return r->allFinite();
}
}  // namespace

// The correlation at no change of view (SolverParams::box_corr_estimate):
// for each box of the newest keyframe and the box before it of the same
// landmark (still in the window), their whitened residuals at the solved
// state, and the least-squares fit of r_a r_b = rho0 e (r_a^2 + r_b^2) / 2 over
// the sides both use, e = exp(-dtheta / box_corr_angle_deg) the decay the
// weight assumes: rho0 = sum e r_a r_b / sum e^2 (r_a^2 + r_b^2) / 2. Pairs outside
// the pose gate are left out (an outlier is not the detector's noise).
void Solver::update_correlation() {
  if (mode_ != Mode::kOnline || !sp_.box_corr_estimate || !(sp_.box_corr_angle_deg > 0) || n_kf_ < 2) return;
  Impl& im = *impl_;
  const std::int64_t oldest = im.kf[head_].id;
  const int sn = kf_slot(n_kf_ - 1);
  const KfSlot& kn = im.kf[sn];
  const ObsData* on = im.obs + static_cast<std::size_t>(sn) * kObsPerKf;
  for (int j = 0; j < kn.n_obs; ++j) {
    const LmSlot& l = im.lm[on[j].lm];
    // A held landmark (LandmarkPriors::hold_poses: started from boxes cut by the
    // border) fits the visible part only, so its residuals are its estimate's
    // error, not the detector's: in the estimate they drove rho0 to its clamp
    // (fr1-like, no priors: 0.72 -> 0.95) and every other box's weight down.
    if (l.pr.hold_poses || l.last_kf != kn.id || l.prev_kf < oldest) continue;
    const int sa = kf_slot(static_cast<int>(l.prev_kf - oldest));
    const KfSlot& ka = im.kf[sa];
    const ObsData* oa = im.obs + static_cast<std::size_t>(sa) * kObsPerKf;
    int ja = -1;
    for (int i = 0; i < ka.n_obs; ++i)
      if (oa[i].lm == on[j].lm) ja = i;
    Vec4 ra, rb;
    if (ja < 0 || !raw_residual(ka.T, l.q, K_, oa[ja], fp_, &ra) || !raw_residual(kn.T, l.q, K_, on[j], fp_, &rb))
      continue;
    if (ra.squaredNorm() > fp_.box_pose_gate_chi2 || rb.squaredNorm() > fp_.box_pose_gate_chi2) continue;
    double rad = 0;
    if (!view_angle(l.q.t, ka.T.t, kn.T.t, &rad)) continue;
    const double e = correlation_decay(rad, sp_);
    for (int k = 0; k < 4; ++k) {
      const std::size_t u = static_cast<std::size_t>(k);
      if (!oa[ja].mask.use[u] || !on[j].mask.use[u]) continue;
      corr_num_ += e * ra(k) * rb(k);
      corr_den_ += e * e * 0.5 * (ra(k) * ra(k) + rb(k) * rb(k));
    }
  }
}

bool Solver::observation_weight(std::int64_t keyframe, std::uint32_t landmark, double* w) const {
  if (!impl_ || n_kf_ == 0) return false;
  const std::int64_t oldest = impl_->kf[head_].id;
  const int li = find_landmark(landmark);
  if (li < 0 || keyframe < oldest || keyframe >= oldest + n_kf_) return false;
  const int slot = kf_slot(static_cast<int>(keyframe - oldest));
  const ObsData* o = impl_->obs + static_cast<std::size_t>(slot) * kObsPerKf;
  for (int j = 0; j < impl_->kf[slot].n_obs; ++j) {
    if (o[j].lm != li) continue;
    if (w) *w = o[j].w;
    return true;
  }
  return false;
}

bool Solver::pose(std::int64_t keyframe, Pose* out) const {
  if (!impl_ || !out || keyframe < 0) return false;
  if (n_kf_ > 0) {
    const std::int64_t oldest = impl_->kf[head_].id;
    if (keyframe >= oldest && keyframe < oldest + n_kf_) {
      *out = impl_->kf[kf_slot(static_cast<int>(keyframe - oldest))].T;
      return true;
    }
  }
  const HistEntry& h = impl_->hist[static_cast<std::size_t>(keyframe % kHistory)];
  if (h.id == keyframe) {
    *out = h.T;
    return true;
  }
  return false;
}

bool Solver::landmark(std::uint32_t id, Quadric* out, bool* constrained, bool* held) const {
  const int li = find_landmark(id);
  if (li < 0 || !out) return false;
  *out = impl_->lm[li].q;
  if (constrained) *constrained = landmark_is_constrained(impl_->lm[li], sp_);
  if (held) *held = impl_->lm[li].pr.hold_poses;
  return true;
}

Pose Solver::latest_pose() const {
  if (!impl_ || n_kf_ == 0) return Pose{};
  return impl_->kf[kf_slot(n_kf_ - 1)].T;
}

}  // namespace objslam
