// FEBio input files (.feb): nodes, solid elements, node sets and element sets.
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads the <Mesh> (FEBio 3.0/4.0) or <Geometry> (2.x) section: <Nodes>, <Elements type="hex8|penta6|
/// tet4"> (penta6 reordered to VTK), <NodeSet> and <ElementSet> in either the child form (<node id="3"/>,
/// <e id="3"/>) or the list form ("1,2,3"). Each named <Elements> block (a part) also becomes an element
/// set of that name. Throws mf::Error with file:line for malformed XML or numbers, unknown element
/// types and ids that are not defined.
Mesh read_febio(const std::filesystem::path& path);

/// Writes FEBio 4.0: one <Elements> block per run of same-type cells, named after the element set that
/// holds exactly those cells if there is one (that set is then not repeated), else "part1", "part2", ...
/// (read back as element sets of those names); every other set as <NodeSet>/<ElementSet> lists.
/// Point and cell data are not written; triangles and quads cannot be written (mf::Error).
void write_febio(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace mf::nodes::io
