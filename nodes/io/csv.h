// Tables and scalars as CSV (RFC 4180 quoting), so a node's table (a JR histogram, surface errors) can be a
// graph output file that a spreadsheet or pandas opens. Written only: tables are results, not inputs.
#pragma once
#include <filesystem>

#include "nodes/types/scalars.h"

namespace mf::nodes::io {

/// Header row = the columns, then one line per row.
void write_table_csv(const Table& table, const std::filesystem::path& path);
/// name,value,unit per entry (values in shortest round-trip form).
void write_scalars_csv(const Scalars& scalars, const std::filesystem::path& path);

}  // namespace mf::nodes::io
