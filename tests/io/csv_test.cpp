// Tables and scalars written as .csv through the registry.
#include <catch2/catch.hpp>

#include "nodes/types/scalars.h"
#include "tests/io/io_test_util.h"

using namespace mf;
using namespace mf::test;

TEST_CASE("a table and scalars are written as CSV, cells with commas and quotes quoted", "[io][csv]") {
  TempDir dir;
  Registry r;
  register_types(r);
  register_io_formats(r);
  Table t;
  t.columns = {"jr", "elements"};
  t.cells = {{"< 0.03", "0"}, {"a, \"b\"", "12"}};
  r.writer_for("table", dir / "t.csv")->write(t, dir / "t.csv");
  CHECK(read_text(dir / "t.csv") == "jr,elements\n< 0.03,0\n\"a, \"\"b\"\"\",12\n");
  Scalars s;
  s.set("mean", 0.25, "mm").set("count", 3);
  r.writer_for("scalars", dir / "s.csv")->write(s, dir / "s.csv");
  CHECK(read_text(dir / "s.csv") == "name,value,unit\nmean,0.25,mm\ncount,3,\n");
  CHECK(dir.files() == std::vector<std::string>{"s.csv", "t.csv"});  // no temporary left
}
