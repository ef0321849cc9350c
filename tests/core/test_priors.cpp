// Priors table, prompt and validator (paper §III-D).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "objslam/core/frontend/priors.hpp"
#include "test_support.hpp"

using objslam::ClassPrior;
using objslam::PriorsTable;
using objslam::Status;

namespace {

struct Problem {
  long line;
  std::string message;
};

void collect(void* ctx, long line, const char* message) {
  static_cast<std::vector<Problem>*>(ctx)->push_back({line, message});
}

std::vector<Problem> check(const std::string& answer, const std::string& vocab, Status* st = nullptr) {
  std::vector<Problem> p;
  const Status s = PriorsTable::check_against_vocab(answer.data(), answer.size(), vocab.data(), vocab.size(), &collect, &p);
  if (st) *st = s;
  return p;
}

std::string dump(const std::vector<Problem>& ps) {
  std::string s;
  for (const auto& p : ps) s += std::to_string(p.line) + ": " + p.message + "\n";
  return s;
}

const std::string kVocab = "chair\ndining table\ncup\n";
const std::string kGood =
    "object,length,width,height,orientation\n"
    "chair,0.5,0.5,0.9,0\n"
    "dining table,1.6,0.9,0.75,1\n"
    "cup,0.09,0.09,0.1,2\n";

}  // namespace

TEST_CASE("prompt: paper text verbatim, then a blank line and one name per line", "[priors]") {
  const std::string vocab = "# my detector\nchair\n\n  dining table  \ncup\n";
  char out[2048];
  const std::size_t n = objslam::build_prompt(vocab.data(), vocab.size(), out, sizeof out);
  const std::string expected = std::string(objslam::kPriorsPrompt) + "\n\nchair\ndining table\ncup\n";
  REQUIRE(n == expected.size());
  REQUIRE(std::string(out) == expected);
  REQUIRE(std::string(objslam::kPriorsPrompt).rfind("Provide commonsense knowledge about the physical dimensions", 0) == 0);
  REQUIRE(std::string(objslam::kPriorsPrompt).find("maintain the same number of objects.") != std::string::npos);
  // Does not fit: 0 and an empty string.
  char small[64];
  REQUIRE(objslam::build_prompt(vocab.data(), vocab.size(), small, sizeof small) == 0);
  REQUIRE(small[0] == 0);
  // Exactly fits (length + terminating zero).
  std::vector<char> exact(expected.size() + 1);
  REQUIRE(objslam::build_prompt(vocab.data(), vocab.size(), exact.data(), exact.size()) == expected.size());
  REQUIRE(objslam::build_prompt(vocab.data(), vocab.size(), exact.data(), exact.size() - 1) == 0);
}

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

TEST_CASE("validator: the good answer passes", "[priors]") {
  Status st;
  const auto p = check(kGood, kVocab, &st);
  INFO(dump(p));
  REQUIRE(p.empty());
  REQUIRE(st == Status::kOk);
  // Order may differ from the vocabulary's.
  const std::string shuffled =
      "object,length,width,height,orientation\ncup,0.09,0.09,0.1,2\nchair,0.5,0.5,0.9,0\ndining table,1.6,0.9,0.75,1\n";
  REQUIRE(check(shuffled, kVocab).empty());
}

TEST_CASE("validator: missing column", "[priors]") {
  const std::string a =
      "object,length,width,height\n"
      "chair,0.5,0.5,0.9\n"
      "dining table,1.6,0.9,0.75\n"
      "cup,0.09,0.09,0.1\n";
  Status st;
  const auto p = check(a, kVocab, &st);
  INFO(dump(p));
  REQUIRE(st == Status::kParseError);
  REQUIRE(p.size() == 4);
  REQUIRE(p[0].line == 1);
  REQUIRE(p[0].message == "header has 4 columns, expected 5: object,length,width,height,orientation");
  for (int i = 1; i <= 3; ++i) {
    REQUIRE(p[i].line == i + 1);
    REQUIRE(p[i].message == "row has 4 fields, expected 5 (object,length,width,height,orientation)");
  }
}

TEST_CASE("validator: missing header, wrong header names", "[priors]") {
  const std::string a = "chair,0.5,0.5,0.9,0\ndining table,1.6,0.9,0.75,1\ncup,0.09,0.09,0.1,2\n";
  auto p = check(a, kVocab);
  INFO(dump(p));
  REQUIRE(p.size() == 1);
  REQUIRE(p[0].line == 1);
  REQUIRE(p[0].message == "missing header line 'object,length,width,height,orientation'");
  const std::string b = "Object,Length,Width,Height,Orientation\n" + kGood.substr(kGood.find('\n') + 1);
  p = check(b, kVocab);
  REQUIRE(p.size() == 1);
  REQUIRE(p[0].line == 1);
  REQUIRE(p[0].message == "header must be exactly 'object,length,width,height,orientation'");
  p = check("", kVocab);
  REQUIRE(p.size() == 5);
  REQUIRE(p[0].line == 0);
  REQUIRE(p[0].message == "empty table: no header line 'object,length,width,height,orientation'");
  REQUIRE(p[1].message == "missing object 'chair' (vocabulary line 1)");
  REQUIRE(p[4].message == "answer has 0 objects, the vocabulary has 3");
}

TEST_CASE("validator: extra, missing, renamed and duplicated objects", "[priors]") {
  const std::string a =
      "object,length,width,height,orientation\n"
      "# a comment keeps line numbers\n"
      "Chair,0.5,0.5,0.9,0\n"          // renamed (case)
      "table,1.6,0.9,0.75,1\n"         // renamed (position of 'dining table')
      "cup,0.09,0.09,0.1,2\n"
      "cup,0.09,0.09,0.1,2\n"          // duplicate
      "lamp,0.3,0.3,0.5,0\n";          // extra
  Status st;
  const auto p = check(a, kVocab, &st);
  INFO(dump(p));
  REQUIRE(st == Status::kParseError);
  REQUIRE(p.size() == 5);
  REQUIRE(p[0].line == 6);
  REQUIRE(p[0].message == "duplicate object 'cup' (first on line 5)");
  REQUIRE(p[1].line == 3);
  REQUIRE(p[1].message ==
          "object 'Chair' is not in the vocabulary; did you mean 'chair' (vocabulary line 1)? names must be copied exactly");
  REQUIRE(p[2].line == 4);
  REQUIRE(p[2].message ==
          "object 'table' is not in the vocabulary; did you mean 'dining table' (vocabulary line 2)? names must be "
          "copied exactly");
  REQUIRE(p[3].line == 7);
  REQUIRE(p[3].message == "unexpected object 'lamp' (not in the vocabulary)");
  REQUIRE(p[4].line == 0);
  REQUIRE(p[4].message == "answer has 5 objects, the vocabulary has 3");

  const std::string missing = "object,length,width,height,orientation\nchair,0.5,0.5,0.9,0\ncup,0.09,0.09,0.1,2\n";
  const auto q = check(missing, kVocab);
  INFO(dump(q));
  REQUIRE(q.size() == 2);
  REQUIRE(q[0].line == 0);
  REQUIRE(q[0].message == "missing object 'dining table' (vocabulary line 2)");
  REQUIRE(q[1].message == "answer has 2 objects, the vocabulary has 3");
}

TEST_CASE("validator: bad values, each with its line", "[priors]") {
  const std::string a =
      "object,length,width,height,orientation\n"
      "chair,-0.5,0.5,0.9,0\n"
      "dining table,1.6,abc,0.75,3\n"
      "cup,nan,inf,0.1x,1.0\n";
  const auto p = check(a, kVocab);
  INFO(dump(p));
  REQUIRE(p.size() == 7);
  REQUIRE(p[0].line == 2);
  REQUIRE(p[0].message == "length '-0.5' must be > 0 metres");
  REQUIRE(p[1].line == 3);
  REQUIRE(p[1].message == "width 'abc' is not a number");
  REQUIRE(p[2].line == 3);
  REQUIRE(p[2].message == "orientation '3' is not 0 (vertical), 1 (horizontal) or 2 (uncertain)");
  REQUIRE(p[3].line == 4);
  REQUIRE(p[3].message == "length 'nan' is not a finite number");
  REQUIRE(p[4].message == "width 'inf' is not a finite number");
  REQUIRE(p[5].line == 4);
  REQUIRE(p[5].message == "height '0.1x' is not a number");
  REQUIRE(p[6].line == 4);
  REQUIRE(p[6].message == "orientation '1.0' is not 0 (vertical), 1 (horizontal) or 2 (uncertain)");
  // The row with bad values still counts as that object (no "missing" report).
  const std::string b =
      "object,length,width,height,orientation\nchair,0.5,0.5,0.9,0\ndining table,1.6,0.9,,1\ncup,0,1e400,0.1,\n";
  const auto q = check(b, kVocab);
  INFO(dump(q));
  REQUIRE(q.size() == 4);
  REQUIRE(q[0].line == 3);
  REQUIRE(q[0].message == "height '' is not a number");
  REQUIRE(q[1].line == 4);
  REQUIRE(q[1].message == "length '0' must be > 0 metres");
  REQUIRE(q[2].message == "width '1e400' is not a finite number");
  REQUIRE(q[3].message == "orientation '' is not 0 (vertical), 1 (horizontal) or 2 (uncertain)");
  // What the table keeps: valid rows only.
  PriorsTable t;
  REQUIRE(t.parse_csv(b.data(), b.size(), nullptr, nullptr) == Status::kParseError);
  REQUIRE(t.size() == 1);
  REQUIRE(std::string(t[0].name.c_str()) == "chair");
}

TEST_CASE("validator: vocabulary problems are reported at line 0 with the vocabulary line", "[priors]") {
  const auto p = check(kGood, "chair\ndining table\ncup\nChair\n");
  INFO(dump(p));
  REQUIRE(p.size() >= 1);
  REQUIRE(p[0].line == 0);
  REQUIRE(p[0].message == "vocabulary line 4: duplicate name 'Chair' (first on line 1)");
}

TEST_CASE("shipped tables pass validation against their vocabularies", "[priors]") {
  for (const char* which : {"coco80", "indoor"}) {
    INFO(which);
    if (std::strcmp(which, "indoor") == 0 && objslam::cap::kMaxPriorClasses < 227) {
      WARN("indoor table (227 rows) exceeds this capacity profile; checked below");
      continue;
    }
    const auto pr = objslam::builtin_priors_text(which);
    const auto vo = objslam::builtin_vocab_text(which);
    std::vector<Problem> p;
    const Status st = PriorsTable::check_against_vocab(pr.text, pr.len, vo.text, vo.len, &collect, &p);
    INFO(dump(p));
    REQUIRE(p.empty());
    REQUIRE(st == Status::kOk);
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
