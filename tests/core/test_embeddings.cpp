// GloVe label embeddings and the similarity ψ.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "objslam/core/frontend/embeddings.hpp"
#include "objslam/core/frontend/priors.hpp"
#include "test_support.hpp"

namespace {
std::map<std::string, std::vector<double>> read_glove() {
  std::map<std::string, std::vector<double>> out;
  const std::string all = objslam::test::slurp(objslam::test::shared_dir() + "/data/semantic/coco80_glove300.csv");
  if (all.empty()) return out;
  std::istringstream in(all);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell, name;
    std::getline(ls, name, ',');
    std::vector<double> v;
    while (std::getline(ls, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
    out[name] = v;
  }
  return out;
}
}  // namespace

TEST_CASE("embeddings reproduce distances computed from the shared CSV", "[embeddings]") {
  OBJSLAM_REQUIRE_SHARED();
  const auto g = read_glove();
  REQUIRE(g.size() == 80);
  double max_err = 0;
  for (const auto& [a, va] : g) {
    REQUIRE(va.size() == 300);
    const int ia = objslam::embedding_index(a.c_str());
    REQUIRE(ia >= 0);
    REQUIRE(std::string(objslam::embedding_label(static_cast<std::size_t>(ia))) == a);
    for (std::size_t k = 0; k < 300; ++k)
      REQUIRE(std::fabs(objslam::embedding_value(static_cast<std::size_t>(ia), k) - va[k]) < 1e-9);
    for (const auto& [b, vb] : g) {
      double s = 0;
      for (std::size_t k = 0; k < 300; ++k) s += (va[k] - vb[k]) * (va[k] - vb[k]);
      const double d = std::sqrt(s);
      const double e = std::fabs(objslam::label_distance(a.c_str(), b.c_str()) - d);
      if (e > max_err) max_err = e;
    }
  }
  REQUIRE(max_err < 1e-9);
}

TEST_CASE("label similarity: related classes closer than unrelated ones", "[embeddings]") {
  const double dog_cat = objslam::label_distance("dog", "cat");
  const double dog_brush = objslam::label_distance("dog", "toothbrush");
  REQUIRE(dog_cat < dog_brush);
  REQUIRE(objslam::label_distance("cat", "dog") == dog_cat);
  REQUIRE(objslam::labels_similar("dog", "cat"));  // default s_th 5.5
  REQUIRE_FALSE(objslam::labels_similar("dog", "toothbrush"));
  REQUIRE_FALSE(objslam::labels_similar("chair", "dining table"));
  REQUIRE(objslam::labels_similar("laptop", "cell phone", 6.5));
  REQUIRE_FALSE(objslam::labels_similar("laptop", "cell phone", 6.0));
  // Tolerant lookup.
  REQUIRE(objslam::label_distance("Cell_Phone", "cell phone") == 0.0);
  REQUIRE(objslam::label_distance("Dining_Table", "chair") == objslam::label_distance("dining table", "chair"));
}

TEST_CASE("label similarity: words not in the table compare by equality, never inf", "[embeddings]") {
  REQUIRE(objslam::embedding_index("radiator") == -1);
  REQUIRE(objslam::label_distance("radiator", "radiator") == 0.0);
  REQUIRE(objslam::labels_similar("radiator", "Radiator"));
  REQUIRE(objslam::label_distance("radiator", "chair") == objslam::kUnknownLabelDistance);
  REQUIRE_FALSE(objslam::labels_similar("radiator", "chair", 100.0));
  REQUIRE(std::isfinite(objslam::label_distance(nullptr, "chair")));
  REQUIRE_FALSE(objslam::labels_similar(nullptr, nullptr));
  REQUIRE(objslam::embedding_label(80) == nullptr);
}

TEST_CASE("label lookup: every table label is found as written and normalised, and spellings agree", "[embeddings]") {
  // The fast path of label_distance (both labels found as written) relies on
  // the table labels being their own normal form.
  for (std::size_t i = 0; i < objslam::kEmbeddingClasses; ++i) {
    const char* name = objslam::embedding_label(i);
    REQUIRE(objslam::embedding_index(name) == static_cast<int>(i));
    REQUIRE(std::string(objslam::normalize_label(name).c_str()) == name);
  }
  // A spelling that needs normalising gives the same distance as the table label.
  REQUIRE(objslam::label_distance("Dining_Table", "chair") == objslam::label_distance("dining table", "chair"));
  REQUIRE(objslam::label_distance("Dining_Table", "dining table") == 0.0);
  REQUIRE(objslam::embedding_index("Potted-Plant") == objslam::embedding_index("potted plant"));
  REQUIRE(objslam::label_distance("chair", "couch") == objslam::label_distance("couch", "chair"));
  REQUIRE(objslam::label_distance("chair", "chair") == 0.0);
}
