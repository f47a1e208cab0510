// Parameter kinds, values, ranges and their canonical (hashable, printable) forms.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mf {

enum class ParamKind { Bool, Int, Float, String, Enum, FloatList, IntList, StringList };

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                                std::vector<std::int64_t>, std::vector<std::string>>;

/// Allowed values of a numeric param (inclusive bounds; lists are checked element-wise).
struct Range {
  std::optional<double> min, max;
};
inline Range any_value() { return {}; }
inline Range at_least(double lo) { return {lo, std::nullopt}; }
inline Range at_most(double hi) { return {std::nullopt, hi}; }
inline Range in_range(double lo, double hi) { return {lo, hi}; }

struct ParamSpec {
  std::string name;
  ParamKind kind = ParamKind::Float;
  ParamValue default_value;
  std::string unit;                  ///< free text, e.g. "mm", "vox", "intensity"; empty = dimensionless
  Range range;
  std::vector<std::string> choices;  ///< for Enum
  std::string doc;
};

const char* kind_name(ParamKind kind);
/// Canonical text of a value: what reports, `plan` and `nodes` print (floats in shortest round-trip form).
std::string param_text(const ParamValue& value);
/// Checks kind, range and choices; returns an error message or nothing.
std::optional<std::string> check_param(const ParamSpec& spec, const ParamValue& value);
/// Parses a command-line or YAML scalar text into a value of the spec's kind (lists: comma-separated
/// or [a, b]). Returns nothing with `error` set when it does not parse.
std::optional<ParamValue> parse_param(const ParamSpec& spec, const std::string& text, std::string& error);

}  // namespace mf
