// elastix parameter files, "(Key value value ...)" one per line with "//" comments: a checked parser whose
// errors name the file, the line and the key, and the formatting of values for writing them.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace mf::nodes::io {

/// One "(Key v1 v2 ...)" line: its values (quotes removed) and where it was.
struct ElastixEntry {
  int line = 0;
  std::vector<std::string_view> values;  ///< views into the file's text
  std::vector<bool> quoted;
};

/// A parsed elastix parameter (or TransformParameters) file. Keys are case-sensitive, as elastix's.
class ElastixParameters {
 public:
  /// Reads and parses `path`. Throws mf::Error ("path:line: ...") for a missing or binary file, a line that
  /// is not "(Key values)" or a comment, an unterminated quote and a key given twice.
  static ElastixParameters read(const std::filesystem::path& path);
  /// Parses `text` as if read from `path` (the path is only named in errors).
  static ElastixParameters parse(std::string text, const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  const ElastixEntry* find(std::string_view key) const;
  bool has(std::string_view key) const { return find(key) != nullptr; }

  /// The one value of `key`; `fallback` when the key is absent, an error when it is absent and fallback is null.
  std::string text(std::string_view key, const char* fallback = nullptr) const;
  /// Exactly `count` numbers (finite) of `key`; an error when absent, of another count or not numbers.
  std::vector<double> numbers(std::string_view key, std::size_t count) const;
  /// The same, `fallback` when the key is absent.
  std::vector<double> numbers(std::string_view key, std::size_t count, const std::vector<double>& fallback) const;
  /// One integer in [lo, hi]; `fallback` when absent (an error when absent without fallback).
  std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi, const std::int64_t* fallback = nullptr) const;
  /// "true" or "false" (quoted or not); `fallback` when absent.
  bool boolean(std::string_view key, bool fallback) const;

  /// "path:line" of a key that is present, else "'path'".
  std::string where(std::string_view key) const;
  /// Throws mf::Error("<where(key)>: (key ...) <what>", help).
  [[noreturn]] void fail(std::string_view key, const std::string& what, const std::string& help) const;

 private:
  std::filesystem::path path_;
  std::unique_ptr<const std::string> text_;  // the views in entries_ point into it: it must not move
  std::map<std::string, ElastixEntry, std::less<>> entries_;
};

/// Numbers in shortest round-trip form ("0.1", "1e-07", "3"), as elastix reads them back exactly.
std::string elastix_number(double v);

/// One parameter line: (key v1 v2 ...), each value written as given (quote strings with elastix_quoted).
std::string elastix_line(std::string_view key, const std::vector<std::string>& values);
/// The same for numbers.
std::string elastix_numbers_line(std::string_view key, const std::vector<double>& values);
/// "\"value\""; throws mf::Error for a value holding a double quote or a line break, which elastix cannot read.
std::string elastix_quoted(std::string_view value);

}  // namespace mf::nodes::io
