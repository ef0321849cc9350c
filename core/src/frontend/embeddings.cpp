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

int embedding_index(const char* label) {
  if (!label) return -1;
  for (std::size_t i = 0; i < kEmbeddingClasses; ++i)
    if (std::strcmp(detail::kEmbeddingLabels[i], label) == 0) return static_cast<int>(i);
  const Label n = normalize_label(label);
  for (std::size_t i = 0; i < kEmbeddingClasses; ++i)
    if (std::strcmp(detail::kEmbeddingLabels[i], n.c_str()) == 0) return static_cast<int>(i);
  return -1;
}

const char* embedding_label(std::size_t i) { return i < kEmbeddingClasses ? detail::kEmbeddingLabels[i] : nullptr; }

double embedding_value(std::size_t i, std::size_t k) {
  if (i >= kEmbeddingClasses || k >= kEmbeddingDim) return 0.0;
  return static_cast<double>(detail::kEmbeddingFixed[i][k]) * 1e-5;
}

double label_distance(const char* a, const char* b) {
  if (!a || !b) return kUnknownLabelDistance;
  if (std::strcmp(a, b) == 0) return 0.0;
  const Label na = normalize_label(a), nb = normalize_label(b);
  if (!na.empty() && na == nb) return 0.0;
  const int ia = embedding_index(a), ib = embedding_index(b);
  if (ia < 0 || ib < 0) return kUnknownLabelDistance;
  std::int64_t sum = 0;
  for (std::size_t k = 0; k < kEmbeddingDim; ++k) {
    const std::int64_t d = static_cast<std::int64_t>(detail::kEmbeddingFixed[ia][k]) - detail::kEmbeddingFixed[ib][k];
    sum += d * d;
  }
  return std::sqrt(static_cast<double>(sum)) * 1e-5;
}

bool labels_similar(const char* a, const char* b, double s_th) {
  if (!std::isfinite(s_th)) s_th = kDefaultLabelSimilarity;
  return label_distance(a, b) <= s_th;
}

}  // namespace objslam
