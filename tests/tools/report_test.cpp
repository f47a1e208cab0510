// framework/html_report.cpp, html_draw.cpp and tools/previews.cpp: the self-contained HTML report, its
// PNG pictures and drawings; `morphflow report`, `run --html`, `cohort collect --html`.
#include <regex>

#include "../cohort/cohort_fixtures.h"
#include "framework/html_report.h"
#include "framework/markup.h"
#include "framework/report.h"
#include "nodes/types/mesh.h"
#include "png_check.h"
#include "tools/previews.h"

namespace mf::test {

namespace {

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

const char* kImageGraph =
    "morphflow: 1\n"
    "nodes:\n"
    "  p: {type: image.phantom, params: {dims: [24, 20, 16], seed: 3}}\n"
    "  s: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: 2}}\n"
    "  st: {type: image.stats, in: {image: s.smoothed}}\n"
    "outputs:\n"
    "  smoothed: {from: s.smoothed, path: out/smoothed.mfv}\n";

struct Rendered {
  Run run;
  std::string html;
};

Rendered render(const TempDir& dir, const char* yaml, const Overrides& o = {}) {
  Rendered r;
  r.run = run_graph(write_yaml(dir, "g.yaml", yaml), dir / "cache", {}, o);
  Cache cache(dir / "cache");
  const Previews previews = builtin_previews();
  HtmlOptions opt;
  opt.registry = &test_registry();
  opt.cache = &cache;
  opt.previews = &previews;
  r.html = report_html(r.run.report, opt);
  return r;
}

}  // namespace

TEST_CASE("a PNG of the report decodes back to its pixels, across several deflate blocks", "[report][html]") {
  for (const int side : {3, 200}) {
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(side) * side * 3);
    for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>((i * 37) % 251);
    const auto png = decode_png(png_bytes(side, side, rgb));
    CHECK(png.width == side);
    CHECK(png.height == side);
    CHECK(png.pixels == rgb);
  }
}

TEST_CASE("base64 gives the RFC 4648 test vectors", "[report][html]") {
  CHECK(base64("") == "");
  CHECK(base64("f") == "Zg==");
  CHECK(base64("fo") == "Zm8=");
  CHECK(base64("foo") == "Zm9v");
  CHECK(base64("foobar") == "Zm9vYmFy");
  CHECK(escape_markup("a<b & \"c\">") == "a&lt;b &amp; &quot;c&quot;&gt;");
}

TEST_CASE("mid slices cut each axis in its middle, superior and anterior up, at the voxels' aspect", "[report][previews]") {
  // value = k (the superior axis): the axial slice is uniform, the others brighten towards the top.
  const std::array<std::int64_t, 3> dims{4, 6, 11};
  std::vector<float> v(4 * 6 * 11);
  for (std::int64_t k = 0; k < 11; ++k)
    for (std::int64_t j = 0; j < 6; ++j)
      for (std::int64_t i = 0; i < 4; ++i) v[i + 4 * (j + 6 * k)] = static_cast<float>(k);
  const auto pics = mid_slices(v, dims, {1.0, 1.0, 2.5}, "image");
  REQUIRE(pics.size() == 3);
  CHECK(pics[0].caption == "image axial k=5");
  CHECK(pics[1].caption == "image coronal j=3");
  CHECK(pics[2].caption == "image sagittal i=2");
  CHECK((pics[0].width == 4 && pics[0].height == 6 && pics[0].aspect == 1.0));
  CHECK((pics[1].width == 4 && pics[1].height == 11 && pics[1].aspect == 2.5));
  CHECK((pics[2].width == 6 && pics[2].height == 11));
  // Axial: k = 5 everywhere, one grey level. Coronal: the top row is k = 10 (white), the bottom k = 0 (black).
  CHECK(std::set<std::uint8_t>(pics[0].rgb.begin(), pics[0].rgb.end()).size() == 1);
  CHECK(pics[1].rgb[0] == 255);
  CHECK(pics[1].rgb[pics[1].rgb.size() - 1] == 0);
}

TEST_CASE("a mesh's boundary cut by each mid plane is drawn over the image slices", "[report][previews]") {
  Grid g;
  g.dims = {20, 20, 20};
  auto img = std::make_shared<Image>(g);
  for (std::size_t i = 0; i < img->data.size(); ++i) img->data[i] = static_cast<float>(i % 7);
  // One hexahedron, the cube [5, 15]^3 mm: each mid plane (index 10) cuts its four side faces.
  Mesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) m.points.push_back({5.0 + 10 * i, 5.0 + 10 * j, 5.0 + 10 * k});
  m.add_cell(CellType::Hexahedron, {0, 1, 3, 2, 4, 5, 7, 6});
  const Previews previews = builtin_previews();
  const auto& draw = previews.overlays.at({"image", "mesh"});
  const auto pics = draw(*img, m);
  REQUIRE(pics.size() == 3);
  for (const auto& p : pics) {
    CHECK(p.lines.size() == 4);
    for (const auto& line : p.lines)
      for (const auto& [x, y] : line) {
        CHECK(x >= 5.5 - 1e-9);
        CHECK(x <= 15.5 + 1e-9);
        CHECK(y >= 20 - 15.5 - 1e-9);
        CHECK(y <= 20 - 5.5 + 1e-9);
      }
  }
}

TEST_CASE("the JSON report gives each node a start time after the nodes it reads have ended", "[report]") {
  TempDir dir;
  auto r = render(dir, kImageGraph);
  REQUIRE(r.run.report.ok());
  const auto back = read_report(write_file(dir / "r.json", report_json(r.run.report)));
  const auto& p = record_of(back, "p");
  const auto& s = record_of(back, "s");
  const auto& st = record_of(back, "st");
  CHECK(p.started >= 0);
  CHECK(s.started >= p.started + p.seconds - 1e-3);
  CHECK(st.started >= s.started + s.seconds - 1e-3);
  CHECK(st.started <= back.total_seconds);
  CHECK(s.sources == std::vector<std::pair<std::string, std::string>>{{"image", "p.image"}});
  CHECK(p.output_names == std::vector<std::string>{"image", "displacement"});
  CHECK(p.output_types == std::vector<std::string>{"image", "field"});
}

TEST_CASE("the HTML report has the graph, the timeline, each node's params and scalars, and image slices inline",
          "[report][html]") {
  TempDir dir;
  const auto r = render(dir, kImageGraph);
  const auto& h = r.html;
  CHECK(h.rfind("<!DOCTYPE html>\n<html>", 0) == 0);
  CHECK(h.find("<h2>Graph</h2>") != std::string::npos);
  CHECK(h.find("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"timeline\"") != std::string::npos);
  CHECK(count_of(h, "<g class=\"bar ran\">") == 3);
  CHECK(h.find("<td class=\"l\">sigma_mm</td><td class=\"l\">2</td>") != std::string::npos);
  CHECK(h.find("<td class=\"l\">stats.mean</td>") != std::string::npos);
  // Pictures: the output's 3 slices above, and in the nodes p (image and |u| of its field) and s.
  CHECK(h.find("<h2>Output images</h2>") != std::string::npos);
  CHECK(count_of(h, "href=\"data:image/png;base64,") == 3 + 3 + 3 + 3);
  CHECK(h.find("image axial k=8") != std::string::npos);
  // Self-contained: nothing fetched (the only URLs are XML namespace names, which are never fetched).
  const std::string rest = std::regex_replace(h, std::regex("xmlns(:[a-z]+)?=\"[^\"]*\""), "");
  CHECK(rest.find("http:") == std::string::npos);
  CHECK(rest.find("https:") == std::string::npos);
  CHECK(rest.find("<script") == std::string::npos);
  CHECK(rest.find("<link") == std::string::npos);
}

TEST_CASE("without Graphviz the graph is drawn by the built-in layered layout", "[report][html]") {
  TempDir dir;
  const auto r = render(dir, kImageGraph);
  const auto svg = graph_svg(r.run.report, "");
  CHECK(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"graph\"", 0) == 0);
  CHECK(count_of(svg, "<rect ") == 3);
  CHECK(count_of(svg, "marker-end=") == 2);  // p -> s -> st
  CHECK(report_dot(r.run.report).find("n0 -> n1;\n  n1 -> n2;\n") != std::string::npos);
}

TEST_CASE("the HTML report of a sweep has the compact comparison with the best marked and a plot per scalar", "[report][html]") {
  TempDir dir;
  Overrides o;
  o.sweeps = {{"s.sigma_mm", "0,1,2"}};
  std::string yaml = kImageGraph;
  yaml += "better: {sd: lower}\n";
  const auto r = render(dir, yaml.c_str(), o);
  CHECK(r.html.find("<h2>Variants</h2>") != std::string::npos);
  CHECK(r.html.find("<th>st.stats.sd &darr;</th>") != std::string::npos);
  CHECK(count_of(r.html, "<td class=\"best\">") == 1);  // the largest sigma smooths most
  CHECK(count_of(r.html, "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"sweep\"") >= 3);
}

TEST_CASE("tables with the same header (a patient's and its atlas's Jacobian-ratio bins) are one grouped bar chart", "[report][html]") {
  TempDir dir;
  Cache cache(dir / "cache");
  RunReport r;
  r.variants = {"base"};
  for (const auto* id : {"quality", "atlas_quality"}) {
    auto t = std::make_shared<Table>();
    t->columns = {"jr", "elements", "percent"};
    t->cells = {{"<0.03", "1", "10"}, {"[0.03,0.2)", "4", "40"}, {"[0.2,1]", "5", "50"}};
    const Digest key = Hasher().str(id).finish();
    cache.store(key, "mesh.quality", 1, {"jr_table"}, {t}, {t->digest()});
    NodeRecord n;
    n.id = id;
    n.type = "mesh.quality";
    n.status = NodeStatus::Cached;
    n.key = key;
    n.output_names = {"jr_table"};
    n.output_types = {"table"};
    r.nodes.push_back(n);
  }
  HtmlOptions opt;
  opt.registry = &test_registry();
  opt.cache = &cache;
  const auto h = report_html(r, opt);
  CHECK(h.find("<h2>Tables</h2>") != std::string::npos);
  CHECK(count_of(h, "class=\"histogram\"") == 1);
  CHECK(h.find("percent by jr") != std::string::npos);
  CHECK(count_of(h, "<title>quality.jr_table: ") == 3);
  CHECK(count_of(h, "<title>atlas_quality.jr_table: ") == 3);
}

TEST_CASE("a mesh output is drawn over the slices of the image output before it", "[report][html]") {
  TempDir dir;
  Cache cache(dir / "cache");
  Grid g;
  g.dims = {20, 20, 20};
  auto img = std::make_shared<Image>(g);
  for (std::size_t i = 0; i < img->data.size(); ++i) img->data[i] = static_cast<float>(i % 5);
  auto mesh = std::make_shared<Mesh>();
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) mesh->points.push_back({5.0 + 10 * i, 5.0 + 10 * j, 5.0 + 10 * k});
  mesh->add_cell(CellType::Hexahedron, {0, 1, 3, 2, 4, 5, 7, 6});
  RunReport r;
  r.variants = {"base"};
  const std::vector<std::pair<std::string, ValuePtr>> values{{"image", img}, {"mesh", mesh}};
  for (const auto& [type, v] : values) {
    const Digest key = Hasher().str(type).finish();
    cache.store(key, "test." + type, 1, {"out"}, {v}, {v->digest()});
    NodeRecord n;
    n.id = "make_" + type;
    n.status = NodeStatus::Ran;
    n.key = key;
    n.output_names = {"out"};
    n.output_types = {type};
    r.nodes.push_back(n);
  }
  const Previews previews = builtin_previews();
  HtmlOptions opt;
  opt.registry = &test_registry();
  opt.cache = &cache;
  opt.previews = &previews;
  const auto h = report_html(r, opt);
  CHECK(h.find("<h2>Meshes over images</h2>\n<p>make_mesh.out over make_image.out</p>") != std::string::npos);
  CHECK(count_of(h, "<polyline fill=\"none\" stroke=\"#ffd700\"") == 3 * 4);
}

TEST_CASE("morphflow report renders a run's JSON, and run --html writes the same page", "[report][html][cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  const auto cache = (dir / "cache").string();
  auto run = run_morphflow(dir, {"run", g.string(), "--cache", cache, "--quiet", "--report", (dir / "r.json").string(), "--html",
                                 (dir / "run.html").string()});
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  auto rep = run_morphflow(dir, {"report", (dir / "r.json").string(), "-o", (dir / "r.html").string(), "--cache", cache}, {}, "report");
  INFO(rep.err);
  REQUIRE(rep.exit_code == 0);
  CHECK(rep.out == "wrote " + (dir / "r.html").string() + "\n");
  for (const auto* page : {"run.html", "r.html"}) {
    const auto h = read_file(dir / page);
    CHECK(count_of(h, "href=\"data:image/png;base64,") == 12);
    CHECK(count_of(h, "<details class=\"node\"") == 3);
  }
  auto bad = run_morphflow(dir, {"report", (dir / "g.yaml").string(), "-o", (dir / "x.html").string()}, {}, "bad");
  CHECK(bad.exit_code == 1);
  CHECK(bad.err.rfind("error: report " + (dir / "g.yaml").string() + " is not a morphflow run report: ", 0) == 0);
  CHECK_FALSE(fs::exists(dir / "x.html"));
}

TEST_CASE("cohort collect --html writes one row per subject with a thumbnail and links each subject's page", "[report][html][cohort]") {
  TempDir dir;
  const auto manifest = four_subjects(dir);
  auto run = run_morphflow(dir, {"cohort", "run", two_images_graph().string(), manifest.string(), "--out", (dir / "out").string(), "--cache",
                                 (dir / "cache").string(), "--jobs", "2", "--quiet"});
  REQUIRE(run.exit_code == 1);  // s3 is broken
  auto collect = run_morphflow(dir, {"cohort", "collect", (dir / "out").string(), "--html", (dir / "cohort.html").string()}, {}, "collect");
  INFO(collect.err);
  CHECK(collect.exit_code == 1);
  const auto h = read_file(dir / "cohort.html");
  CHECK(count_of(h, "<tr class=\"subject\">") == 3);
  CHECK(count_of(h, "href=\"data:image/png;base64,") == 3);  // one thumbnail per done subject
  CHECK(h.find("<a href=\"s1/report.html\">s1</a>") != std::string::npos);
  CHECK(count_of(h, "<tr class=\"stat\">") == 4);
  CHECK(h.find("<li class=\"failure\"><b>s3</b>") != std::string::npos);
  // A timeline of the subjects: three done, one failed.
  CHECK(count_of(h, "<g class=\"bar ran\">") == 3);
  CHECK(count_of(h, "<g class=\"bar failed\">") == 1);
  CHECK(fs::exists(dir / "out/s1/report.html"));
  CHECK_FALSE(fs::exists(dir / "out/s3/report.html"));
}

TEST_CASE("a report rendered by headless Chromium is a picture with something on it", "[report][html][chromium]") {
  const char* candidates[] = {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"};
  std::string browser;
  for (const auto* c : candidates)
    if (::access(c, X_OK) == 0) browser = c;
  if (browser.empty()) {
    WARN("skipped: no Chromium (install Debian's chromium)");
    return;
  }
  TempDir dir;
  const auto r = render(dir, kImageGraph);
  const auto page = write_file(dir / "report.html", r.html);
  const auto shot = dir / "shot.png";
  // A fresh profile in the temp folder; no sandbox (root in CI); no GPU.
  const int rc = wait_exit(spawn({browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                                  "--user-data-dir=" + (dir / "profile").string(), "--window-size=1000,1400",
                                  "--screenshot=" + shot.string(), "file://" + page.string()},
                                 dir / "chromium.out", dir / "chromium.err"));
  INFO(read_file(dir / "chromium.err"));
  REQUIRE(rc == 0);
  const auto png = decode_png(read_file(shot));
  REQUIRE(png.width == 1000);
  REQUIRE(png.height == 1400);
  std::set<std::uint32_t> colours;
  std::size_t ink = 0;
  for (std::size_t i = 0; i + 2 < png.pixels.size(); i += png.channels) {
    const auto r8 = png.pixels[i], g8 = png.pixels[i + 1], b8 = png.pixels[i + 2];
    colours.insert((r8 << 16) | (g8 << 8) | b8);
    ink += (r8 < 240 || g8 < 240 || b8 < 240);
  }
  CHECK(colours.size() > 50);  // text, status colours, grey slices
  CHECK(ink > png.pixels.size() / png.channels / 20);  // more than 5% of the page is not white
}

}  // namespace mf::test
