#include "nodes/io/csv.h"

#include <fstream>
#include <string>
#include <vector>

#include "framework/error.h"
#include "framework/param.h"

namespace mf::nodes::io {

namespace {

// A cell with a comma, quote or line break is quoted, its quotes doubled.
std::string quoted(const std::string& cell) {
  if (cell.find_first_of(",\"\r\n") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void write_rows(const std::vector<std::vector<std::string>>& rows, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) out << (c ? "," : "") << quoted(row[c]);
    out << "\n";
  }
  out.flush();
  if (!out) throw Error("cannot write '" + path.string() + "'", "check the folder exists, is writable and has space");
}

}  // namespace

void write_table_csv(const Table& table, const std::filesystem::path& path) {
  std::vector<std::vector<std::string>> rows{table.columns};
  rows.insert(rows.end(), table.cells.begin(), table.cells.end());
  write_rows(rows, path);
}

void write_scalars_csv(const Scalars& scalars, const std::filesystem::path& path) {
  std::vector<std::vector<std::string>> rows{{"name", "value", "unit"}};
  for (const auto& e : scalars.entries) rows.push_back({e.name, param_text(e.value), e.unit});
  write_rows(rows, path);
}

}  // namespace mf::nodes::io
