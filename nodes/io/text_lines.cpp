#include "nodes/io/text_lines.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>

#include "framework/error.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

TextLines::TextLines(const std::filesystem::path& path, std::string format) : path_(path), format_(std::move(format)) {
  require_file(path);
  in_.open(path, std::ios::binary);
  if (!in_) throw Error("cannot open '" + path.string() + "'", "check the file's permissions");
}

bool TextLines::next(std::string& line) {
  if (unread_) {
    unread_ = false;
    line = last_;
    ++line_number_;
    return true;
  }
  line.clear();
  std::streambuf* buffer = in_.rdbuf();
  int c = buffer->sbumpc();
  if (c == std::char_traits<char>::eof()) return false;
  ++line_number_;
  const char* help = "give the mesh's text file; this one holds binary data, or is damaged";
  for (; c != std::char_traits<char>::eof() && c != '\n'; c = buffer->sbumpc()) {
    const auto byte = static_cast<unsigned char>(c);
    if ((byte < 0x20 && byte != '\t' && byte != '\r' && byte != '\f' && byte != '\v') || byte == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", byte);
      fail("not a valid " + format_ + " file: byte " + code + " in column " + std::to_string(line.size() + 1) + " is not text",
           help);
    }
    if (line.size() == kMaxLine)
      fail("not a valid " + format_ + " file: the line is longer than " + std::to_string(kMaxLine) + " characters", help);
    line.push_back(static_cast<char>(c));
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  last_ = line;
  return true;
}

void TextLines::unread() {
  unread_ = true;
  --line_number_;
}

std::string TextLines::where() const { return path_.string() + ":" + std::to_string(line_number_); }

void TextLines::fail(const std::string& what, const std::string& help) const { throw Error(where() + ": " + what, help); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string quote(std::string_view line) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (!line.empty() && blank(line.front())) line.remove_prefix(1);
  while (!line.empty() && blank(line.back())) line.remove_suffix(1);
  return line.size() <= 80 ? std::string(line) : std::string(line.substr(0, 77)) + "...";
}

namespace {
// One number at the start of s (no leading blanks); returns characters used, 0 if none.
std::size_t number_prefix(std::string_view s, double& out) {
  std::string buf(s.substr(0, 64));
  for (auto& c : buf)
    if (c == 'D' || c == 'd') c = 'E';
  const char* begin = buf.c_str();
  if (*begin == '+') ++begin;  // from_chars rejects a leading '+'
  auto [end, ec] = std::from_chars(begin, buf.c_str() + buf.size(), out);
  if (ec != std::errc()) return 0;
  return static_cast<std::size_t>(end - buf.c_str());
}
}  // namespace

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  return number_prefix(s, out) == s.size();
}

bool parse_int(std::string_view s, std::int64_t& out) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

bool scan_doubles(std::string_view s, std::vector<double>& out) {
  while (true) {
    s = trim(s);
    if (s.empty()) return true;
    double v = 0;
    auto used = number_prefix(s, v);
    if (used == 0) return false;
    out.push_back(v);
    s.remove_prefix(used);
    // A number must end at a blank, a sign (touching numbers) or the end of the line.
    if (!s.empty() && s.front() != ' ' && s.front() != '\t' && s.front() != '-' && s.front() != '+') return false;
  }
}

std::vector<std::string_view> split(std::string_view s, char separator) {
  std::vector<std::string_view> out;
  while (true) {
    auto at = s.find(separator);
    out.push_back(trim(s.substr(0, at)));
    if (at == std::string_view::npos) break;
    s.remove_prefix(at + 1);
    if (trim(s).empty()) break;
  }
  return out;
}

std::vector<std::string_view> split_whitespace(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

std::string to_upper(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::toupper(c); });
  return out;
}

}  // namespace mf::nodes::io
