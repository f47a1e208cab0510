// framework/cohort_manifest.cpp: manifests are read with line and column on every problem, all listed
// before anything runs.
#include "cohort_fixtures.h"

namespace mf::test {

namespace {

// The demo graph without defaults, so that a missing column is an error.
const char* kNoDefaults =
    "morphflow: 1\n"
    "inputs:\n"
    "  fixed:  {type: image}\n"
    "  moving: {type: image}\n"
    "nodes:\n"
    "  smooth: {type: image.smooth, in: {image: moving}, params: {sigma_mm: 2}}\n"
    "  diff:   {type: image.arith, in: {a: fixed, b: smooth.smoothed}, params: {op: abs_diff}}\n"
    "outputs:\n"
    "  diff: {from: diff.result, path: out/diff.nii.gz}\n";

std::vector<std::string> manifest_errors(const fs::path& graph, const fs::path& manifest) {
  try {
    read_manifest(test_registry(), graph, manifest);
  } catch (const GraphError& e) {
    std::vector<std::string> out;
    for (const auto& d : e.diagnostics()) out.push_back(d.str());
    return out;
  }
  FAIL("the manifest was accepted");
  return {};
}

}  // namespace

TEST_CASE("a manifest row gives each subject its inputs relative to the manifest and its set: params", "[cohort][manifest]") {
  TempDir dir;
  write_phantom(dir / "data/a.nii.gz", 0);
  write_phantom(dir / "data/b, with comma.nii.gz", 1);
  auto g = write_yaml(dir, "g.yaml", kNoDefaults);
  auto m = write_file(dir / "sub/manifest.csv",
                      "\xEF\xBB\xBFid, fixed ,moving,set:smooth.sigma_mm\n"
                      "# a comment line, and a blank one:\n"
                      "\n"
                      "p01,../data/a.nii.gz,\"../data/b, with comma.nii.gz\",1.5\n"
                      "p02,../data/a.nii.gz,../data/a.nii.gz,\n");
  const auto rows = read_manifest(test_registry(), g, m);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].id == "p01");
  CHECK(rows[0].line == 4);
  CHECK(rows[0].inputs.at("fixed") == (dir / "data/a.nii.gz").string());
  CHECK(rows[0].inputs.at("moving") == (dir / "data/b, with comma.nii.gz").string());
  CHECK(rows[0].sets == std::vector<std::pair<std::string, std::string>>{{"smooth.sigma_mm", "1.5"}});
  CHECK(rows[1].sets.empty());  // an empty set: cell keeps the graph's value
}

TEST_CASE("an optional graph input may have no column, or an empty cell", "[cohort][manifest]") {
  TempDir dir;
  write_phantom(dir / "a.nii.gz", 0);
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  image: {type: image}\n"
                      "  mask:  {type: image, optional: true}\n"
                      "nodes:\n"
                      "  crop: {type: image.crop, in: {image: image, mask: mask}}\n");
  auto without = write_file(dir / "without.csv", "id,image\np01,a.nii.gz\n");
  CHECK(read_manifest(test_registry(), g, without).at(0).inputs.count("mask") == 0);
  auto empty = write_file(dir / "empty.csv", "id,image,mask\np01,a.nii.gz,\np02,a.nii.gz,a.nii.gz\n");
  const auto rows = read_manifest(test_registry(), g, empty);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].inputs.count("mask") == 0);
  CHECK(rows[1].inputs.at("mask") == (dir / "a.nii.gz").string());
}

TEST_CASE("every manifest problem is listed with its line and column before anything runs", "[cohort][manifest]") {
  TempDir dir;
  write_phantom(dir / "a.nii.gz", 0);
  auto g = write_yaml(dir, "g.yaml", kNoDefaults);
  const auto m = (dir / "manifest.csv").string();
  SECTION("header problems: a missing input column, an unknown column, a set: without a param") {
    write_file(m, "id,fixd,set:smooth\np1,a.nii.gz,1\n");
    CHECK(manifest_errors(g, m) == std::vector<std::string>{
        "error: " + m + ":1:4: column 'fixd' is not an input of g.yaml\nhelp: did you mean 'fixed'?",
        "error: " + m + ":1:9: column 'set:smooth' does not name a param\nhelp: write set:NODE.PARAM, e.g. set:smooth.sigma_mm",
        "error: " + m + ":1:1: the manifest has no column for graph input 'fixed', which has no default and is not optional\n"
        "help: add a column 'fixed' with each subject's file",
        "error: " + m + ":1:1: the manifest has no column for graph input 'moving', which has no default and is not optional\n"
        "help: add a column 'moving' with each subject's file"});
  }
  SECTION("row problems: a duplicate id, a missing file, a short line, a bad id") {
    write_file(m,
               "id,fixed,moving\n"
               "p1,a.nii.gz,a.nii.gz\n"
               "p1,a.nii.gz,nothere.nii.gz\n"
               "p3,a.nii.gz\n"
               "../p4,a.nii.gz,a.nii.gz\n");
    CHECK(manifest_errors(g, m) == std::vector<std::string>{
        "error: " + m + ":3:1: duplicate id 'p1' (first on line 2)\nhelp: give every subject its own id",
        "error: " + m + ":3:13: column 'moving': file 'nothere.nii.gz' does not exist (" + (dir / "nothere.nii.gz").string() +
            ")\nhelp: paths are relative to the manifest's folder",
        "error: " + m + ":4:1: line has 2 cells, the header has 3\nhelp: give every line one cell per column (an empty cell is two commas)",
        "error: " + m + ":5:1: id '../p4' is not a valid folder name\n"
        "help: use letters, digits, '-', '_' and '.' (it names the subject's output folder)"});
  }
  SECTION("a set: column naming an unknown param or an unknown node, once per column") {
    write_file(m,
               "id,fixed,moving,set:smooth.sigma,set:smoth.sigma_mm\n"
               "p1,a.nii.gz,a.nii.gz,1,2\n"
               "p2,a.nii.gz,a.nii.gz,1,2\n");
    const auto errors = manifest_errors(g, m);
    REQUIRE(errors.size() == 2);
    CHECK(errors[0] == "error: " + m + ":2:24: column 'set:smoth.sigma_mm': no node 'smoth'\nhelp: did you mean 'smooth'?");
    CHECK(errors[1].rfind("error: " + m + ":2:22: column 'set:smooth.sigma': node 'smooth' (image.smooth) has no param 'sigma'", 0) == 0);
  }
  SECTION("a set: value out of range, in the row that has it") {
    write_file(m, "id,fixed,moving,set:smooth.sigma_mm\np1,a.nii.gz,a.nii.gz,1\np2,a.nii.gz,a.nii.gz,-4\n");
    const auto errors = manifest_errors(g, m);
    REQUIRE(errors.size() == 1);
    CHECK(errors[0].rfind("error: " + m + ":3:22: column 'set:smooth.sigma_mm': ", 0) == 0);
    CHECK(errors[0].find("-4 is below 0") != std::string::npos);
  }
  SECTION("an empty manifest and one without subjects") {
    write_file(m, "");
    CHECK(manifest_errors(g, m).at(0) == "error: " + m + ":1:1: the manifest is empty\n"
                                           "help: write a header line such as 'id,moving,set:smooth.sigma_mm', then one line per subject");
    write_file(m, "id,fixed,moving\n");
    CHECK(manifest_errors(g, m).at(0) == "error: " + m + ":1:1: the manifest has no subjects\nhelp: add one line per subject under the header");
  }
}

TEST_CASE("cohort run on a bad manifest exits 2 with every problem and creates nothing", "[cohort][manifest][cli]") {
  TempDir dir;
  write_phantom(dir / "a.nii.gz", 0);
  auto g = write_yaml(dir, "g.yaml", kNoDefaults);
  auto m = write_file(dir / "manifest.csv", "id,fixed,moving\np1,a.nii.gz,gone.nii.gz\np1,a.nii.gz,a.nii.gz\n");
  auto r = run_morphflow(dir, {"cohort", "run", g.string(), m.string(), "--out", (dir / "out").string(), "--cache", (dir / "cache").string()});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(m.string() + ":2:13: column 'moving': file 'gone.nii.gz' does not exist") != std::string::npos);
  CHECK(r.err.find(m.string() + ":3:1: duplicate id 'p1' (first on line 2)") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
  CHECK(cache_entry_count(dir / "cache") == 0);
}

}  // namespace mf::test
