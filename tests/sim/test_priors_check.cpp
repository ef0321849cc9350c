// The offline priors tools of sim/llm (paper §III-D): the paper's prompt, and
// an answer checked against its vocabulary (core's table parser first, then the
// names). Moved from tests/core/test_priors.cpp with the code (issue 15).
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "objslam/core/frontend/priors.hpp"
#include "objslam/sim/priors_check.hpp"
#include "report_test_util.hpp"

using objslam::PriorsTable;
using objslam::Status;
using objslam::test::collect;
using objslam::test::dump;
using objslam::test::Problem;

namespace {

std::vector<Problem> check(const std::string& answer, const std::string& vocab, Status* st = nullptr) {
  std::vector<Problem> p;
  const Status s =
      objslam::sim::check_against_vocab(answer.data(), answer.size(), vocab.data(), vocab.size(), &collect, &p);
  if (st) *st = s;
  return p;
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
  const std::size_t n = objslam::sim::build_prompt(vocab.data(), vocab.size(), out, sizeof out);
  const std::string expected = std::string(objslam::sim::kPriorsPrompt) + "\n\nchair\ndining table\ncup\n";
  REQUIRE(n == expected.size());
  REQUIRE(std::string(out) == expected);
  REQUIRE(std::string(objslam::sim::kPriorsPrompt).rfind("Provide commonsense knowledge about the physical dimensions", 0) == 0);
  REQUIRE(std::string(objslam::sim::kPriorsPrompt).find("maintain the same number of objects.") != std::string::npos);
  // Does not fit: 0 and an empty string.
  char small[64];
  REQUIRE(objslam::sim::build_prompt(vocab.data(), vocab.size(), small, sizeof small) == 0);
  REQUIRE(small[0] == 0);
  // Exactly fits (length + terminating zero).
  std::vector<char> exact(expected.size() + 1);
  REQUIRE(objslam::sim::build_prompt(vocab.data(), vocab.size(), exact.data(), exact.size()) == expected.size());
  REQUIRE(objslam::sim::build_prompt(vocab.data(), vocab.size(), exact.data(), exact.size() - 1) == 0);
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
      WARN("indoor table (227 rows) exceeds this capacity profile");
      continue;
    }
    const auto pr = objslam::builtin_priors_text(which);
    const auto vo = objslam::builtin_vocab_text(which);
    std::vector<Problem> p;
    const Status st = objslam::sim::check_against_vocab(pr.text, pr.len, vo.text, vo.len, &collect, &p);
    INFO(dump(p));
    REQUIRE(p.empty());
    REQUIRE(st == Status::kOk);
  }
}

TEST_CASE("vocabulary: names, lines, duplicates and over-long names", "[priors]") {
  const std::string v = "# classes\nchair\n\n  dining table \nDining_Table\n" + std::string(48, 'x') + "\ncup";
  objslam::sim::Vocabulary voc;
  std::vector<Problem> p;
  REQUIRE(voc.parse(v.data(), v.size(), &collect, &p) == Status::kParseError);
  INFO(dump(p));
  REQUIRE(voc.size() == 3);
  REQUIRE(voc[1] == "dining table");
  REQUIRE(voc.line_of(1) == 4);
  REQUIRE(voc.line_of(2) == 7);
  REQUIRE(voc.index_of("cup") == 2);
  REQUIRE(voc.index_of("Cup") == 3);
  REQUIRE(p.size() == 2);
  REQUIRE(p[0].line == 5);
  REQUIRE(p[0].message == "duplicate name 'Dining_Table' (first on line 4)");
  REQUIRE(p[1].line == 6);
  REQUIRE(p[1].message == "name '" + std::string(40, 'x') + "...' is longer than 47 bytes");
}
