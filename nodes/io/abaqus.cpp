#include "nodes/io/abaqus.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

#include "framework/error.h"
#include "nodes/io/element_order.h"
#include "nodes/io/text_lines.h"

namespace mf::nodes::io {

namespace {

const char* const kTypeHelp = "supported: C3D8, C3D8R, C3D8I, C3D8H, C3D6, C3D4 (and their H and T variants)";

struct Keyword {
  std::string name;                           // upper case, e.g. "ELEMENT", "END PART"
  std::map<std::string, std::string> params;  // upper-case keys, values as written (quotes removed)
  bool has(const std::string& key) const { return params.count(key) > 0; }
};

std::string unquote(std::string_view s) {
  s = trim(s);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return std::string(s);
}

struct Where {
  int file = 0;
  int line = 0;
};

struct PendingElement {
  CellType type;
  bool abaqus_wedge;
  std::vector<std::int64_t> node_ids;
  Where where;
};

// Ids first, first + step, ..., last (one id: first == last). A GENERATE line stays one entry, so that a
// huge range costs nothing until it is checked against the ids defined.
struct SetEntry {
  std::int64_t first, last, step;
  Where where;
};

// A set's entries in file order, each run once: naming a set again and again in another set cannot make
// it grow beyond the distinct runs the file writes.
struct SetEntries {
  std::vector<SetEntry> entries;
  std::set<std::array<std::int64_t, 3>> seen;
  void add(const SetEntry& e) {
    if (seen.insert({e.first, e.last, e.step}).second) entries.push_back(e);
  }
};

class Parser {
 public:
  void parse_file(const std::filesystem::path& path);
  Mesh finish();

 private:
  std::vector<std::filesystem::path> files_, open_files_;  // every file read, for errors; the chain of includes
  TextLines* lines_ = nullptr;
  int file_index_ = 0;

  std::vector<std::array<double, 3>> points_;
  std::unordered_map<std::int64_t, std::int64_t> node_index_;
  std::vector<PendingElement> elements_;
  std::unordered_map<std::int64_t, std::int64_t> element_index_;
  std::map<std::string, SetEntries> node_sets_, element_sets_;
  std::map<std::string, std::string> node_names_, element_names_;  // upper case -> first spelling
  int parts_with_nodes_ = 0, instances_ = 0;
  bool in_part_ = false, part_has_nodes_ = false;

  Where here() const { return {file_index_, lines_->line_number()}; }
  [[noreturn]] void fail_at(const Where& w, const std::string& what, const std::string& help) const {
    throw Error(files_[w.file].string() + ":" + std::to_string(w.line) + ": " + what, help);
  }
  Keyword read_keyword(std::string line);
  bool next_data_line(std::string& line);
  void read_nodes(const Keyword& k);
  void read_elements(const Keyword& k);
  void read_set(const Keyword& k, bool nodes);
  std::string required(const Keyword& k, const std::string& key);
  // Abaqus set names are case-insensitive; a set keeps the spelling of its first mention.
  SetEntries& set_named(const std::string& name, bool nodes) {
    auto& names = nodes ? node_names_ : element_names_;
    auto [it, inserted] = names.emplace(to_upper(name), name);
    return (nodes ? node_sets_ : element_sets_)[it->second];
  }
  const SetEntries* find_set(const std::string& name, bool nodes) const {
    const auto& names = nodes ? node_names_ : element_names_;
    auto it = names.find(to_upper(name));
    return it == names.end() ? nullptr : &(nodes ? node_sets_ : element_sets_).at(it->second);
  }
};

Keyword Parser::read_keyword(std::string line) {
  // A keyword line ending with a comma continues on the next line.
  std::string more;
  while (!trim(line).empty() && trim(line).back() == ',' && lines_->next(more)) line += more;
  auto pieces = split(std::string_view(line).substr(1), ',');
  Keyword k;
  for (auto word : split_whitespace(pieces[0])) {
    if (!k.name.empty()) k.name += ' ';
    k.name += to_upper(word);
  }
  for (std::size_t i = 1; i < pieces.size(); ++i) {
    if (pieces[i].empty()) continue;
    auto eq = pieces[i].find('=');
    k.params[to_upper(trim(pieces[i].substr(0, eq)))] = eq == std::string_view::npos ? "" : unquote(pieces[i].substr(eq + 1));
  }
  return k;
}

// The next data line of the current keyword block (comments and blank lines skipped); false at the next
// keyword (left unread) or at the end of the file.
bool Parser::next_data_line(std::string& line) {
  while (lines_->next(line)) {
    auto t = trim(line);
    if (t.empty() || t.rfind("**", 0) == 0) continue;
    if (t.front() == '*') {
      lines_->unread();
      return false;
    }
    return true;
  }
  return false;
}

std::string Parser::required(const Keyword& k, const std::string& key) {
  auto it = k.params.find(key);
  if (it == k.params.end() || it->second.empty())
    lines_->fail("*" + k.name + " needs a " + key + "= parameter", "e.g. *" + k.name + ", " + key + "=name");
  return it->second;
}

void Parser::read_nodes(const Keyword& k) {
  if (k.has("SYSTEM") && to_upper(k.params.at("SYSTEM")) != "R")
    lines_->fail("*NODE, SYSTEM=" + k.params.at("SYSTEM") + " is not supported", "give the nodes in rectangular coordinates");
  if (in_part_ && !part_has_nodes_) {
    part_has_nodes_ = true;
    if (++parts_with_nodes_ > 1)
      lines_->fail("a second *PART defines nodes; morphflow reads one part", "export a flat input file (no parts) or one part");
  }
  const std::string nset = k.has("NSET") ? k.params.at("NSET") : "";
  std::string line;
  while (next_data_line(line)) {
    auto tokens = split(line, ',');
    std::int64_t id;
    std::array<double, 3> p{};
    bool ok = tokens.size() >= 2 && tokens.size() <= 4 && parse_int(tokens[0], id);
    for (std::size_t i = 1; ok && i < tokens.size(); ++i) ok = parse_double(tokens[i], p[i - 1]) && std::isfinite(p[i - 1]);
    if (!ok) lines_->fail("cannot read the node line '" + quote(line) + "'", "a *NODE line is: id, x, y, z");
    if (!node_index_.emplace(id, static_cast<std::int64_t>(points_.size())).second)
      lines_->fail("node " + std::to_string(id) + " is defined twice", "give every node its own id");
    points_.push_back(p);
    if (!nset.empty()) set_named(nset, true).add({id, id, 1, here()});
  }
}

void Parser::read_elements(const Keyword& k) {
  const std::string type = to_upper(required(k, "TYPE"));
  const std::string base = type.substr(0, 4), suffix = type.substr(std::min<std::size_t>(4, type.size()));
  CellType cell = CellType::Hexahedron;
  bool known = suffix.find_first_not_of("RHIT") == std::string::npos;
  if (base == "C3D8") cell = CellType::Hexahedron;
  else if (base == "C3D6") cell = CellType::Wedge;
  else if (base == "C3D4") cell = CellType::Tetra;
  else known = false;
  if (!known) lines_->fail("unknown element type '" + k.params.at("TYPE") + "'", kTypeHelp);
  const std::size_t need = 1 + static_cast<std::size_t>(cell_node_count(cell));
  const std::string elset = k.has("ELSET") ? k.params.at("ELSET") : "";
  std::string line;
  std::vector<std::int64_t> values;
  Where start{};
  while (next_data_line(line)) {
    if (values.empty()) start = here();
    for (auto token : split(line, ',')) {
      std::int64_t v;
      if (!parse_int(token, v))
        lines_->fail("cannot read the element line '" + quote(line) + "'",
                     "an *ELEMENT line is: id, then the node ids, separated by commas");
      values.push_back(v);
    }
    if (values.size() < need) continue;  // the element continues on the next line
    if (values.size() > need)
      fail_at(start, "element " + std::to_string(values[0]) + " has " + std::to_string(values.size() - 1) +
                         " node ids, a " + type + " has " + std::to_string(need - 1),
              "check the element type and the line breaks");
    if (!element_index_.emplace(values[0], static_cast<std::int64_t>(elements_.size())).second)
      fail_at(start, "element " + std::to_string(values[0]) + " is defined twice", "give every element its own id");
    elements_.push_back({cell, cell == CellType::Wedge, {values.begin() + 1, values.end()}, start});
    if (!elset.empty()) set_named(elset, false).add({values[0], values[0], 1, start});
    values.clear();
  }
  if (!values.empty())
    fail_at(start, "element " + std::to_string(values[0]) + " has only " + std::to_string(values.size() - 1) +
                       " of its " + std::to_string(need - 1) + " node ids",
            "check the element type and the line breaks");
}

void Parser::read_set(const Keyword& k, bool nodes) {
  const std::string key = nodes ? "NSET" : "ELSET";
  const std::string name = required(k, key);
  if (nodes && k.has("ELSET"))
    lines_->fail("*NSET, ELSET= is not supported", "list the node ids of the set instead");
  auto& set = set_named(name, nodes);
  const bool generate = k.has("GENERATE");
  std::string line;
  while (next_data_line(line)) {
    auto tokens = split(line, ',');
    if (generate) {
      std::int64_t first, last, step = 1;
      bool ok = (tokens.size() == 2 || tokens.size() == 3) && parse_int(tokens[0], first) && parse_int(tokens[1], last) &&
                (tokens.size() == 2 || parse_int(tokens[2], step)) && step > 0 && last >= first;
      if (!ok) lines_->fail("cannot read the GENERATE line '" + quote(line) + "'",
                            "a GENERATE line is: first, last, step (last >= first, step > 0)");
      set.add({first, last, step, here()});
      continue;
    }
    for (auto token : tokens) {
      std::int64_t id;
      if (parse_int(token, id)) {
        set.add({id, id, 1, here()});
        continue;
      }
      const auto* other = token.empty() ? nullptr : find_set(unquote(token), nodes);
      if (!other || other == &set)
        lines_->fail("'" + quote(token) + "' in *" + key + " " + name + " is neither an id nor a defined " +
                         (nodes ? "node" : "element") + " set",
                     "list ids separated by commas, or names of sets defined above");
      for (const auto& e : other->entries) set.add(e);
    }
  }
}

void Parser::parse_file(const std::filesystem::path& path) {
  if (lines_) {  // an *INCLUDE: one that leads back to an open file would recurse for ever
    std::error_code ec;
    for (const auto& open : open_files_)
      if (std::filesystem::equivalent(open, path, ec))
        lines_->fail("*INCLUDE of '" + path.string() + "', which is already being read (the includes form a loop)",
                     "remove the *INCLUDE that leads back to a file that includes it");
  }
  TextLines lines(path, "Abaqus .inp");
  open_files_.push_back(path);
  TextLines* outer = lines_;
  const int outer_index = file_index_;
  files_.push_back(path);
  const int my_index = static_cast<int>(files_.size()) - 1;
  file_index_ = my_index;
  lines_ = &lines;
  std::string line;
  bool keyword_seen = false;
  while (lines.next(line)) {
    auto t = trim(line);
    if (t.empty() || t.rfind("**", 0) == 0) continue;
    if (t.front() != '*') {
      // Data lines belong to a keyword above them; an included file may continue its includer's keyword.
      if (!outer && !keyword_seen)
        lines.fail("not a valid Abaqus .inp file: the line '" + quote(line) + "' comes before any *keyword line",
                   "an Abaqus input file is made of *KEYWORD lines (*HEADING, *NODE, *ELEMENT, ...) and their data");
      continue;  // data of a keyword that is skipped
    }
    keyword_seen = true;
    Keyword k = read_keyword(std::string(t));
    if (k.name == "NODE") read_nodes(k);
    else if (k.name == "ELEMENT") read_elements(k);
    else if (k.name == "NSET") read_set(k, true);
    else if (k.name == "ELSET") read_set(k, false);
    else if (k.name == "PART") in_part_ = true, part_has_nodes_ = false;
    else if (k.name == "END PART") in_part_ = false;
    else if (k.name == "INSTANCE") {
      if (++instances_ > 1) lines.fail("a second *INSTANCE; morphflow reads one part instance", "export a flat input file");
      std::string data;
      if (next_data_line(data))
        lines.fail("the instance is translated or rotated, which morphflow does not apply",
                   "export the assembly as a flat input file");
    } else if (k.name == "INCLUDE") {
      auto input = required(k, "INPUT");
      auto included = std::filesystem::path(input).is_absolute() ? std::filesystem::path(input) : path.parent_path() / input;
      parse_file(included);
      lines_ = &lines;
      file_index_ = my_index;
    }
  }
  lines_ = outer;
  file_index_ = outer_index;
  open_files_.pop_back();
}

Mesh Parser::finish() {
  Mesh mesh;
  mesh.points = std::move(points_);
  for (const auto& e : elements_) {
    std::vector<std::int64_t> nodes;
    for (auto id : e.node_ids) {
      auto it = node_index_.find(id);
      if (it == node_index_.end())
        fail_at(e.where, "the element refers to node " + std::to_string(id) + ", which is not defined",
                "define the node under *NODE or fix the element's node ids");
      nodes.push_back(it->second);
    }
    mesh.add_cell(e.type, e.abaqus_wedge ? swap_wedge_handedness(nodes) : nodes);
  }
  // Each id of a run must be defined, so a run takes at most one step more than there are ids.
  auto resolve = [&](const std::map<std::string, SetEntries>& sets, const std::unordered_map<std::int64_t, std::int64_t>& index,
                     const char* what, std::map<std::string, std::vector<std::int64_t>>& out) {
    std::vector<char> member(index.size());
    for (const auto& [name, set] : sets) {
      auto& ids = out[name];
      for (const auto& entry : set.entries) {
        const auto steps = (static_cast<std::uint64_t>(entry.last) - static_cast<std::uint64_t>(entry.first)) /
                           static_cast<std::uint64_t>(entry.step);
        for (std::uint64_t k = 0; k <= steps; ++k) {
          const auto id = static_cast<std::int64_t>(static_cast<std::uint64_t>(entry.first) + k * static_cast<std::uint64_t>(entry.step));
          auto it = index.find(id);
          if (it == index.end())
            fail_at(entry.where, std::string(what) + " set '" + name + "' refers to " + what + " " + std::to_string(id) +
                                     ", which is not defined",
                    "remove the id from the set or define the " + std::string(what));
          auto& seen = member[static_cast<std::size_t>(it->second)];
          if (!seen) ids.push_back(it->second);
          seen = 1;
        }
      }
      for (auto i : ids) member[static_cast<std::size_t>(i)] = 0;
    }
  };
  resolve(node_sets_, node_index_, "node", mesh.node_sets);
  resolve(element_sets_, element_index_, "element", mesh.element_sets);
  return mesh;
}

std::string set_name(const std::string& name) {
  bool plain = !name.empty();
  for (char c : name) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  return plain ? name : "\"" + name + "\"";
}

void write_ids(std::FILE* f, const std::vector<std::int64_t>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i)
    std::fprintf(f, "%lld%s", static_cast<long long>(ids[i] + 1), (i + 1 == ids.size() || i % 16 == 15) ? "\n" : ", ");
}

}  // namespace

Mesh read_abaqus(const std::filesystem::path& path) {
  Parser parser;
  parser.parse_file(path);
  return parser.finish();
}

void write_abaqus(const Mesh& mesh, const std::filesystem::path& path) {
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    if (mesh.cell_types[c] == CellType::Triangle || mesh.cell_types[c] == CellType::Quad)
      throw Error("cannot write '" + path.string() + "': element " + std::to_string(c + 1) + " is a " +
                      cell_type_name(mesh.cell_types[c]),
                  "morphflow writes only C3D8, C3D6 and C3D4 solids to .inp; write a .vtu instead");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error("cannot write '" + path.string() + "'", "check that the folder is writable");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(f, std::fclose);
  std::fprintf(f, "*HEADING\nwritten by morphflow: %zu nodes, %zu elements\n*NODE\n", mesh.points.size(), mesh.cell_count());
  for (std::size_t i = 0; i < mesh.points.size(); ++i)
    std::fprintf(f, "%zu, %.17g, %.17g, %.17g\n", i + 1, mesh.points[i][0], mesh.points[i][1], mesh.points[i][2]);
  for (std::size_t c = 0; c < mesh.cell_count(); ++c) {
    const CellType type = mesh.cell_types[c];
    if (c == 0 || mesh.cell_types[c - 1] != type)
      std::fprintf(f, "*ELEMENT, TYPE=%s\n", type == CellType::Hexahedron ? "C3D8" : type == CellType::Wedge ? "C3D6" : "C3D4");
    std::vector<std::int64_t> nodes(mesh.connectivity.begin() + mesh.offsets[c], mesh.connectivity.begin() + mesh.offsets[c + 1]);
    if (type == CellType::Wedge) nodes = swap_wedge_handedness(nodes);
    std::fprintf(f, "%zu", c + 1);
    for (auto n : nodes) std::fprintf(f, ", %lld", static_cast<long long>(n + 1));
    std::fputc('\n', f);
  }
  for (const auto& [name, ids] : mesh.node_sets) {
    std::fprintf(f, "*NSET, NSET=%s\n", set_name(name).c_str());
    write_ids(f, ids);
  }
  for (const auto& [name, ids] : mesh.element_sets) {
    std::fprintf(f, "*ELSET, ELSET=%s\n", set_name(name).c_str());
    write_ids(f, ids);
  }
  if (std::fclose(guard.release()) != 0) throw Error("cannot write '" + path.string() + "'", "check the disk space");
}

}  // namespace mf::nodes::io
