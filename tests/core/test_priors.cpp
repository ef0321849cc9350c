// Priors table parser and validator (paper §III-D); the prompt and the check of
// an answer against its vocabulary are sim/llm's (tests/sim/test_priors_check.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "objslam/core/frontend/priors.hpp"
#include "report_test_util.hpp"
#include "test_support.hpp"

using objslam::ClassPrior;
using objslam::PriorsTable;
using objslam::Status;
using objslam::test::collect;
using objslam::test::dump;
using objslam::test::Problem;

namespace {

const std::string kGood =
    "object,length,width,height,orientation\n"
    "chair,0.5,0.5,0.9,0\n"
    "dining table,1.6,0.9,0.75,1\n"
    "cup,0.09,0.09,0.1,2\n";

}  // namespace

TEST_CASE("parse: a good table with comments, CR LF and a quoted name", "[priors]") {
  const std::string text =
      "# model: test\r\n"
      "object,length,width,height,orientation\r\n"
      "\r\n"
      "\"dining table\",1.6,0.9,0.75,1\r\n"
      " chair , 0.5 , 0.45 , 0.9 , 0 \r\n";
  PriorsTable t;
  std::vector<Problem> p;
  REQUIRE(t.parse_csv(text.data(), text.size(), &collect, &p) == Status::kOk);
  REQUIRE(p.empty());
  REQUIRE(t.size() == 2);
  REQUIRE(std::string(t[0].name.c_str()) == "dining table");
  REQUIRE(t.line_of(0) == 4);
  REQUIRE(t[1].width == 0.45);
  REQUIRE(t[1].orientation == 0);
  const objslam::Vec3 s = t[0].semi_axes_sorted();
  REQUIRE(s.x() == 0.375);
  REQUIRE(s.y() == 0.45);
  REQUIRE(s.z() == 0.8);
  REQUIRE(t.find("chair") == &t[1]);
  REQUIRE(t.find("Dining_Table") == &t[0]);
  REQUIRE(t.find("  DINING   table ") == &t[0]);
  REQUIRE(t.find("table") == nullptr);
}

TEST_CASE("parse: every data row reaches the row function, also the rejected ones", "[priors]") {
  struct Row {
    long line;
    std::string name;  // "-" when the row has none
    bool duplicate;
  };
  std::vector<Row> rows;
  auto on_row = [](void* ctx, long line, const char* name, bool duplicate) {
    static_cast<std::vector<Row>*>(ctx)->push_back({line, name ? name : "-", duplicate});
  };
  const std::string text = kGood + "# comment\n,1,1,1,0\nCup,0.1,abc,0.1,2\n";
  PriorsTable t;
  std::vector<Problem> p;
  REQUIRE(t.parse_csv(text.data(), text.size(), &collect, &p, on_row, &rows) == Status::kParseError);
  REQUIRE(t.size() == 3);
  REQUIRE(rows.size() == 5);
  REQUIRE(rows[0].line == 2);
  REQUIRE(rows[0].name == "chair");
  REQUIRE(rows[2].name == "cup");
  REQUIRE_FALSE(rows[2].duplicate);
  REQUIRE(rows[3].line == 6);
  REQUIRE(rows[3].name == "-");  // empty name
  REQUIRE(rows[4].line == 7);
  REQUIRE(rows[4].name == "Cup");
  REQUIRE(rows[4].duplicate);  // of 'cup' after normalisation, and a bad width
  // The same problems as without a row function.
  std::vector<Problem> q;
  PriorsTable u;
  REQUIRE(u.parse_csv(text.data(), text.size(), &collect, &q) == Status::kParseError);
  REQUIRE(q.size() == p.size());
  for (std::size_t i = 0; i < p.size(); ++i) REQUIRE(q[i].message == p[i].message);
}

TEST_CASE("shipped tables parse, and are the files in core/data", "[priors]") {
  for (const char* which : {"coco80", "indoor"}) {
    INFO(which);
    if (std::strcmp(which, "indoor") == 0 && objslam::cap::kMaxPriorClasses < 227) {
      WARN("indoor table (227 rows) exceeds this capacity profile; checked below");
      continue;
    }
    const auto pr = objslam::builtin_priors_text(which);
    const auto vo = objslam::builtin_vocab_text(which);
    std::vector<Problem> p;
    PriorsTable t;
    const Status st = t.parse_csv(pr.text, pr.len, &collect, &p);
    INFO(dump(p));
    REQUIRE(p.empty());
    REQUIRE(st == Status::kOk);
    // (tests/sim/test_priors_check.cpp checks each against its vocabulary.)
    // The compiled-in bytes are the files in core/data/ (regenerate with
    // tools/make_embeddings.py after editing them).
    const std::string dir = objslam::test::source_dir() + "/core/data/";
    REQUIRE(std::string(pr.text, pr.len) == objslam::test::slurp(dir + "priors_" + which + ".csv"));
    REQUIRE(std::string(vo.text, vo.len) == objslam::test::slurp(dir + "vocab_" + which + ".txt"));
  }
  const PriorsTable& coco = PriorsTable::builtin_coco80();
  REQUIRE(PriorsTable::builtin_status("coco80") == Status::kOk);
  REQUIRE(coco.size() == 80);
  REQUIRE(std::string(coco[0].name.c_str()) == "person");
  REQUIRE(std::string(coco[79].name.c_str()) == "toothbrush");
  REQUIRE(coco.find("cell phone") != nullptr);
  REQUIRE(coco.find("cell_phone") == coco.find("cell phone"));
  const PriorsTable& indoor = PriorsTable::builtin_indoor();
  REQUIRE(&PriorsTable::builtin_indoor() == &indoor);  // built once
  if (objslam::cap::kMaxPriorClasses >= 227) {
    REQUIRE(PriorsTable::builtin_status("indoor") == Status::kOk);
    REQUIRE(indoor.size() == 227);
  } else {
    REQUIRE(PriorsTable::builtin_status("indoor") == Status::kCapacityExceeded);
    REQUIRE(indoor.size() == objslam::cap::kMaxPriorClasses);
    const auto pr = objslam::builtin_priors_text("indoor");
    std::vector<Problem> p;
    PriorsTable t;
    REQUIRE(t.parse_csv(pr.text, pr.len, &collect, &p) == Status::kCapacityExceeded);
    REQUIRE(p.size() == 1);  // reported once, at the first dropped row
    REQUIRE(p[0].line == static_cast<long>(5 + objslam::cap::kMaxPriorClasses + 1));
    REQUIRE(p[0].message == "more than " + std::to_string(objslam::cap::kMaxPriorClasses) +
                                " objects (cap::kMaxPriorClasses); this and all following rows dropped");
  }
  REQUIRE(indoor.find("trash can") != nullptr);
  REQUIRE(indoor.find("radiator") != nullptr);
  // COCO class names against the shared GloVe file's order (when present).
  OBJSLAM_REQUIRE_SHARED();
  const std::string glove = objslam::test::slurp(objslam::test::shared_dir() + "/data/semantic/coco80_glove300.csv");
  std::size_t pos = glove.find('\n') + 1;
  for (std::size_t i = 0; i < 80; ++i) {
    const std::size_t comma = glove.find(',', pos);
    REQUIRE(glove.substr(pos, comma - pos) == coco[i].name.c_str());
    pos = glove.find('\n', comma) + 1;
  }
}

TEST_CASE("shipped values are plausible: volumes ordered as common sense says", "[priors]") {
  const PriorsTable& c = PriorsTable::builtin_coco80();
  auto vol = [&](const char* n) {
    const ClassPrior* p = c.find(n);
    REQUIRE(p != nullptr);
    return p->length * p->width * p->height;
  };
  REQUIRE(vol("cup") < vol("laptop"));
  REQUIRE(vol("laptop") < vol("chair"));
  REQUIRE(vol("chair") < vol("bed"));
  REQUIRE(vol("bed") < vol("car"));
  REQUIRE(c.find("refrigerator")->orientation == 0);
  REQUIRE(c.find("dining table")->orientation == 1);
}
