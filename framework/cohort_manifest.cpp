// The cohort manifest: CSV parsing, and every row checked against the graph before anything runs.
#include "framework/cohort.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "framework/graph_expand.h"

namespace mf {

namespace fs = std::filesystem;

namespace {

struct Cell {
  std::string text;
  int line = 0, column = 0;  ///< where the cell starts (1-based)
};

// RFC 4180 with the usual liberties: quoted cells may hold commas, quotes ("") and newlines; unquoted
// cells are trimmed; blank lines and lines starting with '#' are skipped; a UTF-8 BOM is ignored.
std::vector<std::vector<Cell>> parse_csv(const std::string& text, const std::string& file, std::vector<Diagnostic>& diags) {
  std::vector<std::vector<Cell>> rows;
  std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line = 1, col = 1;
  auto advance = [&](char c) {
    if (c == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  };
  while (i < text.size()) {
    // Start of a record.
    if (text[i] == '\n' || text[i] == '\r' || text[i] == '#') {
      while (i < text.size() && text[i] != '\n') advance(text[i++]);
      if (i < text.size()) advance(text[i++]);
      continue;
    }
    std::vector<Cell> row;
    while (true) {
      Cell cell{{}, line, col};
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) advance(text[i++]);
      if (i < text.size() && text[i] == '"') {
        cell.column = col;
        advance(text[i++]);
        bool closed = false;
        while (i < text.size()) {
          if (text[i] == '"') {
            if (i + 1 < text.size() && text[i + 1] == '"') {
              cell.text += '"';
              advance(text[i++]);
              advance(text[i++]);
              continue;
            }
            advance(text[i++]);
            closed = true;
            break;
          }
          cell.text += text[i];
          advance(text[i++]);
        }
        if (!closed) {
          diags.push_back({{file, cell.line, cell.column}, "a quoted cell is not closed", "end it with a double quote"});
          rows.push_back(std::move(row));
          return rows;
        }
        while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) advance(text[i++]);
      } else {
        while (i < text.size() && text[i] != ',' && text[i] != '\n') cell.text += text[i], advance(text[i++]);
        while (!cell.text.empty() && (cell.text.back() == ' ' || cell.text.back() == '\t' || cell.text.back() == '\r'))
          cell.text.pop_back();
      }
      row.push_back(std::move(cell));
      if (i < text.size() && text[i] == ',') {
        advance(text[i++]);
        continue;
      }
      if (i < text.size() && text[i] != '\n') {
        diags.push_back({{file, line, col}, "unexpected text after a quoted cell", "put a comma after the closing quote"});
        while (i < text.size() && text[i] != '\n') advance(text[i++]);
      }
      if (i < text.size()) advance(text[i++]);
      break;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// A subject id becomes a folder name: no path separators, nothing a shell or Slurm would mangle.
bool valid_id(const std::string& id) {
  if (id.empty() || id == "." || id == ".." || id.size() > 128) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

// The graph's inputs, read from a pipeline loaded with placeholder paths would need files; the raw
// document is enough: names and whether each may be left out (it has a default, or is optional).
struct GraphInputs {
  std::vector<std::string> names;
  std::set<std::string> may_omit;
};

GraphInputs graph_inputs(const fs::path& graph) {
  std::vector<Diagnostic> ignored;  // load_pipeline reports the graph's own problems
  auto doc = detail::parse_graph_file(fs::absolute(graph), ignored);
  GraphInputs g;
  for (const auto& in : doc.inputs) {
    g.names.push_back(in.name);
    if (!in.default_path.empty() || in.optional) g.may_omit.insert(in.name);
  }
  return g;
}

}  // namespace

std::vector<CohortRow> read_manifest(const Registry& registry, const fs::path& graph, const fs::path& manifest) {
  std::vector<Diagnostic> diags;
  const std::string file = manifest.string();
  std::ifstream in(manifest, std::ios::binary);
  if (!in) throw GraphError({{{file, 0, 0}, "manifest '" + file + "' does not exist", "check the path"}});
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto table = parse_csv(buffer.str(), file, diags);
  if (table.empty()) {
    diags.push_back({{file, 1, 1}, "the manifest is empty",
                     "write a header line such as 'id,moving,set:smooth.sigma_mm', then one line per subject"});
    throw GraphError(diags);
  }
  // The header: id, graph inputs, set:NODE.PARAM, each once.
  const auto inputs = graph_inputs(graph);
  const auto& header = table.front();
  int id_col = -1;
  std::map<std::string, int> seen;
  std::vector<std::string> allowed{"id"};
  for (const auto& n : inputs.names) allowed.push_back(n);
  for (std::size_t c = 0; c < header.size(); ++c) {
    const auto& h = header[c];
    const SourceLoc at{file, h.line, h.column};
    if (auto [it, fresh] = seen.emplace(h.text, static_cast<int>(c)); !fresh) {
      diags.push_back({at, "duplicate column '" + h.text + "'", "keep one column per name"});
      continue;
    }
    if (h.text == "id") id_col = static_cast<int>(c);
    else if (h.text.rfind("set:", 0) == 0) {
      if (h.text.find('.', 4) == std::string::npos)
        diags.push_back({at, "column '" + h.text + "' does not name a param", "write set:NODE.PARAM, e.g. set:smooth.sigma_mm"});
    } else if (std::find(inputs.names.begin(), inputs.names.end(), h.text) == inputs.names.end()) {
      diags.push_back({at, "column '" + h.text + "' is not an input of " + graph.filename().string(),
                       detail::did_you_mean(h.text, allowed, "columns are id, the graph's inputs and set:NODE.PARAM")});
    }
  }
  if (id_col < 0) diags.push_back({{file, header.front().line, 1}, "the manifest has no 'id' column", "add a column 'id' naming each subject"});
  for (const auto& name : inputs.names)
    if (!seen.count(name) && !inputs.may_omit.count(name))
      diags.push_back({{file, header.front().line, 1}, "the manifest has no column for graph input '" + name + "', which has no default and is not optional",
                       "add a column '" + name + "' with each subject's file"});
  // The rows: a cell per column, a unique valid id, files that exist.
  std::vector<CohortRow> rows;
  std::map<std::string, int> id_lines;
  const fs::path base = fs::absolute(manifest).parent_path();
  for (std::size_t r = 1; r < table.size(); ++r) {
    const auto& cells = table[r];
    const int line = cells.empty() ? 0 : cells.front().line;
    if (cells.size() != header.size()) {
      diags.push_back({{file, line, 1}, "line has " + std::to_string(cells.size()) + " cells, the header has " + std::to_string(header.size()),
                       "give every line one cell per column (an empty cell is two commas)"});
      continue;
    }
    CohortRow row;
    row.line = line;
    for (std::size_t c = 0; c < header.size(); ++c) {
      const auto& name = header[c].text;
      const auto& cell = cells[c];
      const SourceLoc at{file, cell.line, cell.column};
      if (static_cast<int>(c) == id_col) {
        row.id = cell.text;
        if (!valid_id(row.id))
          diags.push_back({at, "id '" + row.id + "' is not a valid folder name",
                           "use letters, digits, '-', '_' and '.' (it names the subject's output folder)"});
        else if (auto [it, fresh] = id_lines.emplace(row.id, line); !fresh)
          diags.push_back({at, "duplicate id '" + row.id + "' (first on line " + std::to_string(it->second) + ")",
                           "give every subject its own id"});
      } else if (name.rfind("set:", 0) == 0) {
        if (!cell.text.empty()) row.sets.push_back({name.substr(4), cell.text});
      } else if (seen.count(name) && seen[name] == static_cast<int>(c) &&
                 std::find(inputs.names.begin(), inputs.names.end(), name) != inputs.names.end()) {
        if (cell.text.empty()) {
          if (!inputs.may_omit.count(name))
            diags.push_back({at, "column '" + name + "' is empty and the graph input has no default and is not optional", "give this subject's file"});
          continue;
        }
        const fs::path path = fs::path(cell.text).is_absolute() ? fs::path(cell.text) : base / cell.text;
        std::error_code ec;
        if (!fs::exists(path, ec))
          diags.push_back({at, "column '" + name + "': file '" + cell.text + "' does not exist (" + path.lexically_normal().string() + ")",
                           "paths are relative to the manifest's folder"});
        row.inputs[name] = path.lexically_normal().string();
      }
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty() && diags.empty())
    diags.push_back({{file, header.front().line, 1}, "the manifest has no subjects", "add one line per subject under the header"});
  if (!diags.empty()) throw GraphError(diags);

  // Each row against the graph (params named by `set:` columns, their values, the input types): a
  // problem of a column is reported once, at the first row that shows it.
  std::map<std::string, int> col_of;
  for (std::size_t c = 0; c < header.size(); ++c) col_of[header[c].text] = static_cast<int>(c);
  std::set<std::string> reported;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    Overrides o;
    o.set = rows[r].sets;
    for (const auto& [name, path] : rows[r].inputs) o.inputs[name] = path;
    try {
      load_pipeline(registry, graph, o);
    } catch (const GraphError& e) {
      for (const auto& d : e.diagnostics()) {
        // "--set NODE.PARAM" / "--input NAME" (also in the message of a command-line problem) -> that column.
        std::string column;
        for (const auto& [name, c] : col_of) {
          const std::string flag = name.rfind("set:", 0) == 0 ? "--set " + name.substr(4) : "--input " + name;
          if (d.loc.file == flag || d.message.rfind(flag, 0) == 0) column = name;
        }
        if (column.empty()) {
          if (reported.insert(d.str()).second) diags.push_back(d);  // the graph's own problem
          continue;
        }
        std::string message = d.message;
        const std::string flag = column.rfind("set:", 0) == 0 ? "--set " + column.substr(4) : "--input " + column;
        if (message.rfind(flag + ": ", 0) == 0) message = message.substr(flag.size() + 2);
        if (!reported.insert(column + "\n" + message).second) continue;
        const auto& cell = table[r + 1][col_of[column]];
        diags.push_back({{file, cell.line, cell.column}, "column '" + column + "': " + message, d.help});
      }
    }
  }
  if (!diags.empty()) throw GraphError(diags);
  return rows;
}

}  // namespace mf
