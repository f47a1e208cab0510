#include "nodes/io/elastix_parameters.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/io/text_lines.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// The text of a line without a "//" comment (outside quotes).
std::string_view strip_comment(std::string_view line) {
  bool in_quote = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') in_quote = !in_quote;
    else if (!in_quote && line[i] == '/' && i + 1 < line.size() && line[i + 1] == '/') return line.substr(0, i);
  }
  return line;
}

std::string_view trim_blanks(std::string_view s) {
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace

ElastixParameters ElastixParameters::read(const std::filesystem::path& path) {
  require_file(path);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error("cannot open '" + path.string() + "': " + ec.message(), "check that the file is readable");
  // The text is kept while the chain is read, and every TransformParameters value becomes a double.
  std::string what(1, '\'');
  what.append(path.string()).append("' (an elastix parameter file of ").append(std::to_string(size)).append(" bytes)");
  require_memory(checked_product({static_cast<std::uint64_t>(size), 2}), what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "'", "check that the file is readable");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uint64_t>(in.gcount()) != size)
    throw Error("cannot read '" + path.string() + "': it changed while being read", "read it again");
  return parse(std::move(text), path);
}

ElastixParameters ElastixParameters::parse(std::string text, const std::filesystem::path& path) {
  ElastixParameters p;
  p.path_ = path;
  p.text_ = std::make_unique<const std::string>(std::move(text));
  const std::string_view all(*p.text_);
  const auto fail_at = [&](int line, const std::string& what, const std::string& help) {
    throw Error(path.string() + ":" + std::to_string(line) + ": " + what, help);
  };
  int line_number = 0;
  for (std::size_t at = 0; at <= all.size();) {
    const auto end = std::min(all.find('\n', at), all.size());
    const std::string_view raw = all.substr(at, end - at);
    at = end + 1;
    ++line_number;
    for (char c : raw)
      if (static_cast<unsigned char>(c) < 0x20 && !blank(c))
        fail_at(line_number, "not an elastix parameter file: binary data",
                "give a TransformParameters.*.txt that elastix wrote (text)");
    std::string_view line = trim_blanks(strip_comment(raw));
    if (line.empty()) continue;
    if (line.front() != '(' || line.back() != ')')
      fail_at(line_number, "not an elastix parameter line: " + quote(line),
              "each line is a comment (//) or one parameter in parentheses, e.g. (Transform \"AffineTransform\")");
    line = trim_blanks(line.substr(1, line.size() - 2));
    std::size_t i = 0;
    while (i < line.size() && !blank(line[i]) && line[i] != '"') ++i;
    const std::string key(line.substr(0, i));
    if (key.empty()) fail_at(line_number, "a parameter line without a name: " + quote(raw), "write (Name value ...)");
    ElastixEntry entry;
    entry.line = line_number;
    while (true) {
      while (i < line.size() && blank(line[i])) ++i;
      if (i >= line.size()) break;
      if (line[i] == '"') {
        const auto close = line.find('"', i + 1);
        if (close == std::string_view::npos)
          fail_at(line_number, "(" + key + " ...) has an unterminated quote", "close the string with a double quote");
        entry.values.push_back(line.substr(i + 1, close - i - 1));
        entry.quoted.push_back(true);
        i = close + 1;
      } else {
        const std::size_t start = i;
        while (i < line.size() && !blank(line[i]) && line[i] != '"') ++i;
        entry.values.push_back(line.substr(start, i - start));
        entry.quoted.push_back(false);
      }
    }
    if (p.entries_.count(key))
      fail_at(line_number, "(" + key + " ...) is given twice (first on line " + std::to_string(p.entries_.at(key).line) + ")",
              "keep one of them");
    p.entries_.emplace(key, std::move(entry));
  }
  return p;
}

const ElastixEntry* ElastixParameters::find(std::string_view key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}

std::string ElastixParameters::where(std::string_view key) const {
  std::string s;
  if (const auto* e = find(key)) return s.append(path_.string()).append(1, ':').append(std::to_string(e->line));
  return s.append(1, '\'').append(path_.string()).append(1, '\'');
}

void ElastixParameters::fail(std::string_view key, const std::string& what, const std::string& help) const {
  throw Error(where(key) + ": (" + std::string(key) + " ...) " + what, help);
}

std::string ElastixParameters::text(std::string_view key, const char* fallback) const {
  const auto* e = find(key);
  if (!e) {
    if (fallback) return fallback;
    fail(key, "is missing", "a TransformParameters file that elastix wrote has it; add (" + std::string(key) + " ...)");
  }
  if (e->values.size() != 1)
    fail(key, "has " + std::to_string(e->values.size()) + " values where one is expected", "give exactly one value");
  return std::string(e->values[0]);
}

std::vector<double> ElastixParameters::numbers(std::string_view key, std::size_t count) const {
  const auto* e = find(key);
  if (!e) fail(key, "is missing", "a TransformParameters file that elastix wrote has it; add (" + std::string(key) + " ...)");
  if (e->values.size() != count)
    fail(key, "has " + std::to_string(e->values.size()) + " values where " + std::to_string(count) + " are expected",
         "give " + std::to_string(count) + " numbers (check NumberOfParameters, the grid size and the image dimension)");
  std::vector<double> out(count);
  for (std::size_t i = 0; i < count; ++i)
    if (!parse_double(e->values[i], out[i]) || !std::isfinite(out[i]))
      fail(key, "value " + std::to_string(i + 1) + " " + quote(e->values[i]) + " is not a finite number", "give numbers");
  return out;
}

std::vector<double> ElastixParameters::numbers(std::string_view key, std::size_t count,
                                               const std::vector<double>& fallback) const {
  return has(key) ? numbers(key, count) : fallback;
}

std::int64_t ElastixParameters::integer(std::string_view key, std::int64_t lo, std::int64_t hi,
                                        const std::int64_t* fallback) const {
  if (!has(key) && fallback) return *fallback;
  const std::string v = text(key);
  std::int64_t out = 0;
  if (!parse_int(v, out)) fail(key, quote(v) + " is not an integer", "give a whole number");
  if (out < lo || out > hi)
    fail(key, "= " + v + " is outside " + std::to_string(lo) + ".." + std::to_string(hi), "give a value in that range");
  return out;
}

bool ElastixParameters::boolean(std::string_view key, bool fallback) const {
  if (!has(key)) return fallback;
  const std::string v = to_lower(text(key));
  if (v == "true") return true;
  if (v == "false") return false;
  fail(key, quote(v) + " is neither \"true\" nor \"false\"", "write \"true\" or \"false\"");
}

std::string elastix_number(double v) {
  if (v == 0) return "0";  // never "-0"
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string elastix_line(std::string_view key, const std::vector<std::string>& values) {
  std::string s(1, '(');
  s.append(key);
  for (const auto& v : values) s.append(1, ' ').append(v);
  s.append(")\n");
  return s;
}

std::string elastix_numbers_line(std::string_view key, const std::vector<double>& values) {
  std::string s(1, '(');
  s.reserve(key.size() + 4 + 12 * values.size());
  s.append(key);
  for (double v : values) s.append(1, ' ').append(elastix_number(v));
  s.append(")\n");
  return s;
}

std::string elastix_quoted(std::string_view value) {
  if (value.find_first_of("\"\n\r") != std::string_view::npos)
    throw Error("cannot write " + quote(value) + " into an elastix parameter file: it holds a double quote or a line break",
                "rename the file or folder");
  std::string s(1, '"');
  s.append(value).append(1, '"');
  return s;
}

}  // namespace mf::nodes::io
