// mesh.quality on the shared face FE model (../shared/data/mesh/face.node/.elem); skips when absent.
#include <catch2/catch.hpp>

#include <filesystem>
#include <iostream>
#include <string>

#include "framework/registry.h"
#include "nodes/io/convert.h"
#include "nodes/io/register_io.h"
#include "nodes/mesh/quality.h"
#include "nodes/types/register_types.h"

using namespace mf;
using namespace mf::nodes::mesh;

TEST_CASE("the shared face model is valid and its JR table is the thesis's, to its one decimal", "[mesh][quality][shared]") {
  const std::filesystem::path node = std::filesystem::path(MF_SHARED_DATA) / "mesh" / "face.node";
  if (!std::filesystem::exists(node)) {
    WARN("skipped: " << node << " absent");
    return;
  }
  static Registry registry;
  register_types(registry);
  register_io_formats(registry);
  auto mesh = std::dynamic_pointer_cast<const Mesh>(nodes::io::read_any(registry, node));
  REQUIRE(mesh);
  const auto out = quality_run({mesh, mesh}, {}, null_context());
  std::cout << "face model JR table (thesis: 0 / 6.7 / 17.8 / 36.7 / 34.2 / 4.7 %):\n";
  for (const auto& row : out.jr_table->cells) std::cout << "  " << row[0] << ": " << row[1] << " elements, " << row[2] << " %\n";
  std::cout << out.stats->summary() << "\n";
  CHECK(out.stats->get("elements").value() == 6342);
  CHECK(out.stats->get("hexahedra").value() == 6024);
  CHECK(out.stats->get("wedges").value() == 318);
  CHECK(out.stats->get("invalid").value() == 0);
  CHECK(out.stats->get("epsilon").value() == Approx(0.0).margin(1e-15));
  // the raw model's table as the issue quotes it (thesis Table 6.2's layout), rounded to 0.1 %
  const double thesis[6] = {0.0, 6.7, 17.8, 36.7, 34.2, 4.7};
  for (int b = 0; b < 6; ++b) CHECK(std::stod(out.jr_table->cells[b][2]) == Approx(thesis[b]).margin(0.05));
}
