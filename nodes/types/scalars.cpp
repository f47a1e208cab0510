#include "nodes/types/scalars.h"

#include <sstream>

#include "framework/param.h"

namespace mf {

Scalars& Scalars::set(std::string name, double value, std::string unit) {
  for (auto& e : entries)
    if (e.name == name) {
      e.value = value;
      e.unit = std::move(unit);
      return *this;
    }
  entries.push_back({std::move(name), value, std::move(unit)});
  return *this;
}

std::optional<double> Scalars::get(const std::string& name) const {
  for (const auto& e : entries)
    if (e.name == name) return e.value;
  return std::nullopt;
}

Digest Scalars::digest() const {
  Hasher h;
  h.str(kTypeName).u64(entries.size());
  for (const auto& e : entries) h.str(e.name).f64(e.value).str(e.unit);
  return h.finish();
}

void Scalars::encode(ByteWriter& w) const {
  w.put<std::uint64_t>(entries.size());
  for (const auto& e : entries) {
    w.put_str(e.name);
    w.put(e.value);
    w.put_str(e.unit);
  }
}

std::shared_ptr<const Value> Scalars::decode(ByteReader& r) {
  auto s = std::make_shared<Scalars>();
  auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    NamedNumber e;
    e.name = r.get_str();
    e.value = r.get<double>();
    e.unit = r.get_str();
    s->entries.push_back(std::move(e));
  }
  return s;
}

std::string Scalars::summary() const {
  std::ostringstream s;
  s << "scalars";
  const char* sep = " ";
  for (const auto& e : entries) {
    s << sep << e.name << "=" << param_text(e.value) << (e.unit.empty() ? "" : " ") << e.unit;
    sep = ", ";
  }
  return s.str();
}

Digest Table::digest() const {
  Hasher h;
  h.str(kTypeName).u64(columns.size());
  for (const auto& c : columns) h.str(c);
  h.u64(cells.size());
  for (const auto& row : cells) {
    h.u64(row.size());
    for (const auto& c : row) h.str(c);
  }
  return h.finish();
}

void Table::encode(ByteWriter& w) const {
  w.put_strs(columns);
  w.put<std::uint64_t>(cells.size());
  for (const auto& row : cells) w.put_strs(row);
}

std::shared_ptr<const Value> Table::decode(ByteReader& r) {
  auto t = std::make_shared<Table>();
  t->columns = r.get_strs();
  auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) t->cells.push_back(r.get_strs());
  return t;
}

std::string Table::summary() const {
  return "table " + std::to_string(cells.size()) + " rows x " + std::to_string(columns.size()) + " columns";
}

std::vector<std::vector<std::string>> Table::rows() const {
  std::vector<std::vector<std::string>> out;
  out.push_back(columns);
  out.insert(out.end(), cells.begin(), cells.end());
  return out;
}

}  // namespace mf
