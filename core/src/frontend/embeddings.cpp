// Label similarity ψ from GloVe vectors (see embeddings.hpp). Distances are
// computed in exact integer arithmetic (vectors in units of 1e-5, squared
// differences summed in int64), so they are identical on every architecture.
#include "objslam/core/frontend/embeddings.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "objslam/core/frontend/priors.hpp"

namespace objslam {

namespace detail {
extern const char* const kEmbeddingLabels[80];
extern const std::int32_t kEmbeddingFixed[80][300];
}  // namespace detail

static_assert(kEmbeddingClasses == 80 && kEmbeddingDim == 300, "embedding table shape");

namespace {

std::int64_t squared_distance_fixed(std::size_t ia, std::size_t ib) {
  std::int64_t sum = 0;
  for (std::size_t k = 0; k < kEmbeddingDim; ++k) {
    const std::int64_t d = static_cast<std::int64_t>(detail::kEmbeddingFixed[ia][k]) - detail::kEmbeddingFixed[ib][k];
    sum += d * d;
  }
  return sum;
}

/// The 80 x 80 distances and the labels in strcmp order, computed once. The
/// association and the merge test compare every detection with every
/// landmark each frame (hundreds of pairs); computing 300-d distances and
/// scanning the 80 names per pair was 9 % of a frame (perf, objslam-bench-system).
/// Same exact integer sums as before, so the values are bit-identical.
struct Tables {
  double dist[kEmbeddingClasses][kEmbeddingClasses];
  std::uint8_t sorted[kEmbeddingClasses];  // row indices by label, strcmp order
  Tables() {
    for (std::size_t i = 0; i < kEmbeddingClasses; ++i) {
      dist[i][i] = 0.0;
      for (std::size_t j = 0; j < i; ++j)
        dist[i][j] = dist[j][i] = std::sqrt(static_cast<double>(squared_distance_fixed(i, j))) * 1e-5;
    }
    for (std::size_t i = 0; i < kEmbeddingClasses; ++i) sorted[i] = static_cast<std::uint8_t>(i);
    // Insertion sort: 80 entries, once, no allocation.
    for (std::size_t i = 1; i < kEmbeddingClasses; ++i)
      for (std::size_t j = i; j > 0 && std::strcmp(detail::kEmbeddingLabels[sorted[j - 1]],
                                                   detail::kEmbeddingLabels[sorted[j]]) > 0;
           --j) {
        const std::uint8_t t = sorted[j];
        sorted[j] = sorted[j - 1];
        sorted[j - 1] = t;
      }
  }
};

const Tables& tables() {
  static const Tables t;  // thread-safe one-time initialisation, static storage (no heap)
  return t;
}

/// Row of an exact table label, or -1 (binary search over the sorted names).
int exact_index(const char* label) {
  const Tables& t = tables();
  std::size_t lo = 0, hi = kEmbeddingClasses;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    const int c = std::strcmp(detail::kEmbeddingLabels[t.sorted[mid]], label);
    if (c == 0) return t.sorted[mid];
    if (c < 0) lo = mid + 1;
    else hi = mid;
  }
  return -1;
}

}  // namespace

void prepare_label_distances() { (void)tables(); }

int embedding_index(const char* label) {
  if (!label) return -1;
  const int i = exact_index(label);
  if (i >= 0) return i;
  const Label n = normalize_label(label);
  return exact_index(n.c_str());
}

const char* embedding_label(std::size_t i) { return i < kEmbeddingClasses ? detail::kEmbeddingLabels[i] : nullptr; }

double embedding_value(std::size_t i, std::size_t k) {
  if (i >= kEmbeddingClasses || k >= kEmbeddingDim) return 0.0;
  return static_cast<double>(detail::kEmbeddingFixed[i][k]) * 1e-5;
}

double label_distance(const char* a, const char* b) {
  if (!a || !b) return kUnknownLabelDistance;
  if (std::strcmp(a, b) == 0) return 0.0;
  // Fast path: both are table labels as written. Table labels are already
  // normalised, so their normalised forms are equal only when the rows are.
  const int ra = exact_index(a), rb = exact_index(b);
  if (ra >= 0 && rb >= 0) return tables().dist[ra][rb];
  const Label na = normalize_label(a), nb = normalize_label(b);
  if (!na.empty() && na == nb) return 0.0;
  // embedding_index() without repeating the exact lookups and normalisations above.
  const int ia = ra >= 0 ? ra : exact_index(na.c_str());
  const int ib = rb >= 0 ? rb : exact_index(nb.c_str());
  if (ia < 0 || ib < 0) return kUnknownLabelDistance;
  return tables().dist[ia][ib];
}

bool labels_similar(const char* a, const char* b, double s_th) {
  if (!std::isfinite(s_th)) s_th = kDefaultLabelSimilarity;
  return label_distance(a, b) <= s_th;
}

}  // namespace objslam
