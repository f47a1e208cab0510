#include "nodes/io/febio.h"

#include <vtk_expat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <unordered_map>

#include "framework/error.h"
#include "framework/markup.h"
#include "nodes/io/element_order.h"
#include "nodes/io/text_lines.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

namespace {

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;
  int line = 0;
  std::vector<std::unique_ptr<XmlNode>> children;

  const std::string* attribute(const std::string& key) const {
    auto it = attributes.find(key);
    return it == attributes.end() ? nullptr : &it->second;
  }
};

struct XmlBuilder {
  XML_Parser parser = nullptr;
  std::unique_ptr<XmlNode> root;
  std::vector<XmlNode*> stack;  // nullptr: an element that is skipped
};

// Whether the reader looks at an element `depth` levels below the root (0: the root itself): the root's
// <Mesh> or <Geometry>, their <Nodes>, <Elements>, <NodeSet> and <ElementSet>, and those blocks' <node>,
// <elem> and set items. Skipping the rest keeps memory to the mesh, and the tree shallow however deep
// the file nests.
bool wanted(std::size_t depth, const XmlNode* parent, const std::string& name) {
  if (depth == 0) return true;
  if (!parent) return false;
  if (depth == 1) return name == "Mesh" || name == "Geometry";
  if (depth == 2) return name == "Nodes" || name == "Elements" || name == "NodeSet" || name == "ElementSet";
  if (depth == 3) return parent->name == "Nodes" ? name == "node" : parent->name == "Elements" ? name == "elem" : true;
  return false;
}

void on_start(void* data, const XML_Char* name, const XML_Char** attributes) {
  auto* b = static_cast<XmlBuilder*>(data);
  if (!wanted(b->stack.size(), b->stack.empty() ? nullptr : b->stack.back(), name)) {
    b->stack.push_back(nullptr);
    return;
  }
  auto node = std::make_unique<XmlNode>();
  node->name = name;
  node->line = static_cast<int>(XML_GetCurrentLineNumber(b->parser));
  for (int i = 0; attributes[i]; i += 2) node->attributes[attributes[i]] = attributes[i + 1];
  XmlNode* raw = node.get();
  if (b->stack.empty()) b->root = std::move(node);
  else b->stack.back()->children.push_back(std::move(node));
  b->stack.push_back(raw);
}

void on_end(void* data, const XML_Char*) { static_cast<XmlBuilder*>(data)->stack.pop_back(); }

void on_text(void* data, const XML_Char* text, int length) {
  auto* b = static_cast<XmlBuilder*>(data);
  if (!b->stack.empty() && b->stack.back()) b->stack.back()->text.append(text, static_cast<std::size_t>(length));
}

std::unique_ptr<XmlNode> parse_xml(const std::filesystem::path& path) {
  require_file(path);
  std::ifstream in(path, std::ios::binary);
  XmlBuilder b;
  b.parser = XML_ParserCreate(nullptr);
  std::unique_ptr<std::remove_pointer_t<XML_Parser>, void (*)(XML_Parser)> guard(b.parser, XML_ParserFree);
  XML_SetUserData(b.parser, &b);
  XML_SetElementHandler(b.parser, on_start, on_end);
  XML_SetCharacterDataHandler(b.parser, on_text);
  std::vector<char> chunk(1 << 20);
  bool last = false;
  while (!last) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    last = !in;
    if (XML_Parse(b.parser, chunk.data(), static_cast<int>(in.gcount()), last) == XML_STATUS_ERROR)
      throw Error(path.string() + ":" + std::to_string(XML_GetCurrentLineNumber(b.parser)) +
                      ": not a valid FEBio .feb file: malformed XML: " + XML_ErrorString(XML_GetErrorCode(b.parser)),
                  "fix the file's XML (an FEBio .feb file is XML)");
  }
  if (!b.root) throw Error("'" + path.string() + "' holds no XML element", "give an FEBio .feb file");
  return std::move(b.root);
}

struct Pending {
  CellType type;
  std::vector<std::int64_t> node_ids;
  int line;
};

struct SetEntry {
  std::int64_t id;
  int line;
};

class Reader {
 public:
  explicit Reader(std::filesystem::path path) : path_(std::move(path)) {}
  Mesh read();

 private:
  std::filesystem::path path_;
  std::vector<std::array<double, 3>> points_;
  std::unordered_map<std::int64_t, std::int64_t> node_index_, element_index_;
  std::vector<Pending> elements_;
  std::map<std::string, std::vector<SetEntry>> node_sets_, element_sets_;

  [[noreturn]] void fail(int line, const std::string& what, const std::string& help) const {
    throw Error(path_.string() + ":" + std::to_string(line) + ": " + what, help);
  }
  std::int64_t id_of(const XmlNode& n) const {
    std::int64_t id;
    const std::string* s = n.attribute("id");
    if (!s || !parse_int(*s, id)) fail(n.line, "<" + n.name + "> needs an integer id attribute", "e.g. <" + n.name + " id=\"1\">");
    return id;
  }
  void read_nodes(const XmlNode& block);
  void read_elements(const XmlNode& block);
  void read_set(const XmlNode& block, std::map<std::string, std::vector<SetEntry>>& sets);
};

void Reader::read_nodes(const XmlNode& block) {
  for (const auto& child : block.children) {
    if (child->name != "node") continue;
    auto id = id_of(*child);
    auto values = split(trim(child->text), ',');
    std::array<double, 3> p{};
    bool ok = values.size() == 3;
    for (int i = 0; ok && i < 3; ++i) ok = parse_double(values[i], p[i]) && std::isfinite(p[i]);
    if (!ok) fail(child->line, "cannot read the coordinates '" + quote(child->text) + "' of node " + std::to_string(id),
                  "a node is <node id=\"1\">x,y,z</node>");
    if (!node_index_.emplace(id, static_cast<std::int64_t>(points_.size())).second)
      fail(child->line, "node " + std::to_string(id) + " is defined twice", "give every node its own id");
    points_.push_back(p);
  }
}

void Reader::read_elements(const XmlNode& block) {
  const std::string* type = block.attribute("type");
  CellType cell;
  if (type && *type == "hex8") cell = CellType::Hexahedron;
  else if (type && *type == "penta6") cell = CellType::Wedge;
  else if (type && *type == "tet4") cell = CellType::Tetra;
  else fail(block.line, "unknown element type '" + (type ? *type : std::string()) + "'", "supported: hex8, penta6, tet4");
  std::string set;
  if (const auto* name = block.attribute("name")) set = *name;
  else if (const auto* elset = block.attribute("elset")) set = *elset;
  for (const auto& child : block.children) {
    if (child->name != "elem") continue;
    auto id = id_of(*child);
    std::vector<std::int64_t> ids;
    for (auto token : split(trim(child->text), ',')) {
      std::int64_t v;
      if (!parse_int(token, v))
        fail(child->line, "cannot read the node ids '" + quote(child->text) + "' of element " + std::to_string(id),
             "an element is <elem id=\"1\">n1,n2,...</elem>");
      ids.push_back(v);
    }
    if (static_cast<int>(ids.size()) != cell_node_count(cell))
      fail(child->line, "element " + std::to_string(id) + " has " + std::to_string(ids.size()) + " nodes, a " + *type + " has " +
                            std::to_string(cell_node_count(cell)),
           "check the element type");
    if (!element_index_.emplace(id, static_cast<std::int64_t>(elements_.size())).second)
      fail(child->line, "element " + std::to_string(id) + " is defined twice", "give every element its own id");
    elements_.push_back({cell, std::move(ids), child->line});
    if (!set.empty()) element_sets_[set].push_back({id, child->line});
  }
}

void Reader::read_set(const XmlNode& block, std::map<std::string, std::vector<SetEntry>>& sets) {
  const std::string* name = block.attribute("name");
  if (!name || name->empty()) fail(block.line, "<" + block.name + "> needs a name attribute", "e.g. <" + block.name + " name=\"fixed\">");
  auto& set = sets[*name];
  for (const auto& child : block.children) set.push_back({id_of(*child), child->line});
  if (!trim(block.text).empty() && block.children.empty())
    for (auto token : split(trim(block.text), ',')) {
      std::int64_t id;
      if (!parse_int(token, id))
        fail(block.line, "cannot read the id '" + quote(token) + "' in <" + block.name + " name=\"" + *name + "\">",
             "list ids separated by commas");
      set.push_back({id, block.line});
    }
}

Mesh Reader::read() {
  auto root = parse_xml(path_);
  if (root->name != "febio_spec")
    throw Error("'" + path_.string() + "' is not an FEBio file (its root element is <" + root->name + ">)",
                "an FEBio input file starts with <febio_spec version=\"...\">");
  const XmlNode* section = nullptr;
  for (const auto& child : root->children)
    if (child->name == "Mesh" || child->name == "Geometry") section = child.get();
  if (!section) throw Error("'" + path_.string() + "' has no <Mesh> or <Geometry> section", "export the model with its mesh");
  for (const auto& child : section->children) {
    if (child->name == "Nodes") read_nodes(*child);
    else if (child->name == "Elements") read_elements(*child);
    else if (child->name == "NodeSet") read_set(*child, node_sets_);
    else if (child->name == "ElementSet") read_set(*child, element_sets_);
  }
  Mesh mesh;
  mesh.points = std::move(points_);
  for (const auto& e : elements_) {
    std::vector<std::int64_t> nodes;
    for (auto id : e.node_ids) {
      auto it = node_index_.find(id);
      if (it == node_index_.end())
        fail(e.line, "the element refers to node " + std::to_string(id) + ", which is not defined", "define the node under <Nodes>");
      nodes.push_back(it->second);
    }
    mesh.add_cell(e.type, e.type == CellType::Wedge ? swap_wedge_handedness(nodes) : nodes);
  }
  auto resolve = [&](const std::map<std::string, std::vector<SetEntry>>& sets,
                     const std::unordered_map<std::int64_t, std::int64_t>& index, const std::string& what,
                     std::map<std::string, std::vector<std::int64_t>>& out) {
    for (const auto& [name, entries] : sets) {
      auto& ids = out[name];
      for (const auto& entry : entries) {
        auto it = index.find(entry.id);
        if (it == index.end())
          fail(entry.line, what + " set '" + name + "' refers to " + what + " " + std::to_string(entry.id) + ", which is not defined",
               "remove the id from the set or define the " + what);
        ids.push_back(it->second);
      }
    }
  };
  resolve(node_sets_, node_index_, "node", mesh.node_sets);
  resolve(element_sets_, element_index_, "element", mesh.element_sets);
  return mesh;
}

void write_list(std::FILE* f, const char* tag, const std::string& name, const std::vector<std::int64_t>& ids) {
  std::fprintf(f, "\t\t<%s name=\"%s\">", tag, escape_markup(name).c_str());
  for (std::size_t i = 0; i < ids.size(); ++i) std::fprintf(f, "%s%lld", i ? "," : "", static_cast<long long>(ids[i] + 1));
  std::fprintf(f, "</%s>\n", tag);
}

}  // namespace

Mesh read_febio(const std::filesystem::path& path) { return Reader(path).read(); }

void write_febio(const Mesh& mesh, const std::filesystem::path& path) {
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    if (mesh.cell_types[c] == CellType::Triangle || mesh.cell_types[c] == CellType::Quad)
      throw Error("cannot write '" + path.string() + "': element " + std::to_string(c + 1) + " is a " +
                      cell_type_name(mesh.cell_types[c]),
                  "morphflow writes only hex8, penta6 and tet4 solids to .feb; write a .vtu instead");
  // Runs of same-type cells become <Elements> blocks.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    if (c == 0 || mesh.cell_types[c] != mesh.cell_types[c - 1]) runs.push_back({c, c + 1});
    else runs.back().second = c + 1;
  std::vector<std::string> run_names;
  std::map<std::string, bool> used;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    std::string name = "part" + std::to_string(r + 1);
    for (const auto& [set, ids] : mesh.element_sets) {
      bool same = !used[set] && ids.size() == runs[r].second - runs[r].first;
      for (std::size_t i = 0; same && i < ids.size(); ++i) same = ids[i] == static_cast<std::int64_t>(runs[r].first + i);
      if (same) {
        name = set;
        used[set] = true;
        break;
      }
    }
    run_names.push_back(name);
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error("cannot write '" + path.string() + "'", "check that the folder is writable");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(f, std::fclose);
  std::fprintf(f, "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n<!-- written by morphflow -->\n"
                  "<febio_spec version=\"4.0\">\n\t<Mesh>\n\t\t<Nodes name=\"nodes\">\n");
  for (std::size_t i = 0; i < mesh.points.size(); ++i)
    std::fprintf(f, "\t\t\t<node id=\"%zu\">%.17g,%.17g,%.17g</node>\n", i + 1, mesh.points[i][0], mesh.points[i][1], mesh.points[i][2]);
  std::fprintf(f, "\t\t</Nodes>\n");
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const CellType type = mesh.cell_types[runs[r].first];
    std::fprintf(f, "\t\t<Elements type=\"%s\" name=\"%s\">\n",
                 type == CellType::Hexahedron ? "hex8" : type == CellType::Wedge ? "penta6" : "tet4", escape_markup(run_names[r]).c_str());
    for (std::size_t c = runs[r].first; c < runs[r].second; ++c) {
      std::vector<std::int64_t> nodes(mesh.connectivity.begin() + mesh.offsets[c], mesh.connectivity.begin() + mesh.offsets[c + 1]);
      if (type == CellType::Wedge) nodes = swap_wedge_handedness(nodes);
      std::fprintf(f, "\t\t\t<elem id=\"%zu\">", c + 1);
      for (std::size_t i = 0; i < nodes.size(); ++i) std::fprintf(f, "%s%lld", i ? "," : "", static_cast<long long>(nodes[i] + 1));
      std::fprintf(f, "</elem>\n");
    }
    std::fprintf(f, "\t\t</Elements>\n");
  }
  for (const auto& [name, ids] : mesh.node_sets) write_list(f, "NodeSet", name, ids);
  for (const auto& [name, ids] : mesh.element_sets)
    if (!used[name]) write_list(f, "ElementSet", name, ids);
  std::fprintf(f, "\t</Mesh>\n</febio_spec>\n");
  if (std::fclose(guard.release()) != 0) throw Error("cannot write '" + path.string() + "'", "check the disk space");
}

}  // namespace mf::nodes::io
