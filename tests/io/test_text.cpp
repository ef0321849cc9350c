// Text helpers: numbers, exact timestamps, CSV splitting and header checks.
#include <catch2/catch.hpp>

#include "io_test_util.hpp"
#include "objslam/io/csv.hpp"

using namespace objslam::io;
using objslam::test_io::has_diag;

TEST_CASE("parse_double accepts decimals only, rejects NaN/Inf and junk") {
  double v = -1;
  REQUIRE(parse_double("1.5", v));
  REQUIRE(v == 1.5);
  REQUIRE(parse_double("+4", v));
  REQUIRE(v == 4.0);
  REQUIRE(parse_double("-2e3", v));
  REQUIRE(v == -2000.0);
  for (const char* bad : {"", "nan", "NaN", "inf", "-inf", "1e999", "1.5x", "abc", " 1", "1,5", "+"}) {
    INFO(bad);
    REQUIRE_FALSE(parse_double(bad, v));
  }
}

TEST_CASE("parse_int is whole-string and range-checked") {
  int v = 0;
  REQUIRE(parse_int("42", v));
  REQUIRE(v == 42);
  REQUIRE(parse_int("-7", v));
  REQUIRE(v == -7);
  REQUIRE_FALSE(parse_int("4.0", v));
  REQUIRE_FALSE(parse_int("99999999999", v));
  REQUIRE_FALSE(parse_int("", v));
}

TEST_CASE("timestamps are exact integer nanoseconds") {
  std::int64_t t = 0;
  REQUIRE(parse_timestamp_ns("1341841278.8427", t));
  REQUIRE(t == 1341841278842700000LL);
  REQUIRE(parse_timestamp_ns("1311868164.363181", t));
  REQUIRE(t == 1311868164363181000LL);
  REQUIRE(parse_timestamp_ns("5", t));
  REQUIRE(t == 5000000000LL);
  REQUIRE(parse_timestamp_ns("0.0000000015", t));  // rounds half up at the 10th digit
  REQUIRE(t == 2);
  REQUIRE(parse_timestamp_ns("1.5e1", t));
  REQUIRE(t == 15000000000LL);
  for (const char* bad : {"", ".", "-1.0", "1.2.3", "abc", "1.0s", "99999999999999"}) {
    INFO(bad);
    REQUIRE_FALSE(parse_timestamp_ns(bad, t));
  }
  REQUIRE(format_timestamp(1341841278842700000LL) == "1341841278.842700");
  REQUIRE(format_timestamp(1999999500LL) == "2.000000");  // rounding carries into the seconds
  REQUIRE(format_timestamp(1000000499LL) == "1.000000");
}

TEST_CASE("split_csv trims, keeps empty fields and handles quotes") {
  bool ok = false;
  auto f = split_csv(" a , b,,\"c, d\",\"e \"\"q\"\"\"", &ok);
  REQUIRE(ok);
  REQUIRE(f.size() == 5);
  REQUIRE(f[0] == "a");
  REQUIRE(f[1] == "b");
  REQUIRE(f[2].empty());
  REQUIRE(f[3] == "c, d");
  REQUIRE(f[4] == "e \"q\"");
  split_csv("\"open", &ok);
  REQUIRE_FALSE(ok);
  REQUIRE(csv_quote("dining table") == "dining table");
  REQUIRE(csv_quote("a,b") == "\"a,b\"");
  auto back = split_csv(csv_quote("x \"y\", z"), &ok);
  REQUIRE(ok);
  REQUIRE(back.size() == 1);
  REQUIRE(back[0] == "x \"y\", z");
}

TEST_CASE("split_ws splits on blanks, tabs and commas like associate.py") {
  auto f = split_ws("1.0\trgb/a.png,  x ");
  REQUIRE(f.size() == 3);
  REQUIRE(f[1] == "rgb/a.png");
}

TEST_CASE("CsvTable: header by name, wrong field counts reported with line numbers") {
  Diagnostics d;
  CsvTable t;
  const std::string text = "# comment\n\nb,a,extra\n1,2,3\n4,5\n\n# c\n6,7,8,9\n10,11,12\n";
  REQUIRE(t.parse(text, "t.csv", {"a", "b"}, {}, d));
  REQUIRE(t.header_line() == 3);
  REQUIRE(t.column("a") == 1);
  REQUIRE(t.column("b") == 0);
  REQUIRE(t.column("zzz") == -1);
  REQUIRE(t.rows().size() == 2);
  REQUIRE(t.rows()[0].line == 4);
  REQUIRE(t.rows()[1].line == 9);
  REQUIRE(has_diag(d, "t.csv:3: warning: unknown column 'extra'"));
  REQUIRE(has_diag(d, "t.csv:5: warning: expected 3 fields, got 2"));
  REQUIRE(has_diag(d, "t.csv:8: warning: expected 3 fields, got 4"));
  REQUIRE(d.errors() == 0);
  REQUIRE(d.warnings() == 3);
}

TEST_CASE("CsvTable: missing required column is an error at the header line") {
  Diagnostics d;
  CsvTable t;
  REQUIRE_FALSE(t.parse("\nx,y\n1,2\n", "h.csv", {"x", "z"}, {}, d));
  REQUIRE(has_diag(d, "h.csv:2: error: header lacks column(s) z"));
  Diagnostics e;
  REQUIRE_FALSE(t.parse("# only comments\n", "e.csv", {"x"}, {}, e));
  REQUIRE(has_diag(e, "e.csv: error: empty file"));
  Diagnostics g;
  REQUIRE_FALSE(t.parse("x,x\n", "g.csv", {"x"}, {}, g));
  REQUIRE(has_diag(g, "g.csv:1: error: column 'x' appears twice"));
}

TEST_CASE("split_lines numbers lines and strips CR") {
  auto l = split_lines("a\r\nb\n\nc");
  REQUIRE(l.size() == 4);
  REQUIRE(l[0].text == "a");
  REQUIRE(l[2].text.empty());
  REQUIRE(l[3].number == 4);
  REQUIRE(l[3].text == "c");
}

TEST_CASE("path helpers") {
  REQUIRE(path_stem("a/b/1341841278.8427.txt") == "1341841278.8427");
  REQUIRE(path_filename("a/b/") == "b");
  REQUIRE(join_path("d", "x.txt") == "d/x.txt");
  REQUIRE(join_path("d/", "x.txt") == "d/x.txt");
  REQUIRE(join_path("d", "/abs") == "/abs");
}
