// Line-by-line text input with file:line error messages, and number parsing for FE text formats.
#pragma once
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace mf::nodes::io {

/// A text file read one line at a time (CR/LF tolerant), remembering where it is for errors.
class TextLines {
 public:
  /// Throws mf::Error if the file does not exist or cannot be opened. `format` names the kind of file in
  /// errors, e.g. "ANSYS .node".
  TextLines(const std::filesystem::path& path, std::string format);
  /// The next line without its line ending; false at the end of the file. Throws mf::Error ("path:line:
  /// not a valid <format> file: ...") at a control character other than tab, CR, form feed and vertical
  /// tab (binary data), and at a line longer than kMaxLine.
  bool next(std::string& line);
  static constexpr std::size_t kMaxLine = 1 << 20;
  /// Puts the last line back so that the next call to next() returns it again.
  void unread();
  int line_number() const { return line_number_; }
  /// "path:line"
  std::string where() const;
  const std::filesystem::path& path() const { return path_; }
  /// Throws mf::Error("path:line: what", help).
  [[noreturn]] void fail(const std::string& what, const std::string& help) const;

 private:
  std::filesystem::path path_;
  std::string format_;
  std::ifstream in_;
  std::string last_;
  bool unread_ = false;
  int line_number_ = 0;
};

/// Skips spaces and tabs.
std::string_view trim(std::string_view s);

/// `line` without blanks and line ends around it, cut to 80 characters (with "..."), to quote it in an error.
std::string quote(std::string_view line);

/// Parses the whole of `s` (trimmed) as a number; false if anything else is there. Accepts Fortran's
/// D exponent (1.0D-03).
bool parse_double(std::string_view s, double& out);
bool parse_int(std::string_view s, std::int64_t& out);

/// Reads numbers one after another from `s`, also where they touch without a space
/// ("0.57E-01-0.40E-02" is two numbers); false if something that is not a number is found.
bool scan_doubles(std::string_view s, std::vector<double>& out);

/// Splits on a separator character, trimming each piece; a trailing separator adds no empty piece.
std::vector<std::string_view> split(std::string_view s, char separator);

/// Splits on runs of spaces and tabs.
std::vector<std::string_view> split_whitespace(std::string_view s);

/// Lowercase / uppercase ASCII copy.
std::string to_lower(std::string_view s);
std::string to_upper(std::string_view s);

}  // namespace mf::nodes::io
