#include "framework/param.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace mf {

const char* kind_name(ParamKind kind) {
  switch (kind) {
    case ParamKind::Bool: return "bool";
    case ParamKind::Int: return "int";
    case ParamKind::Float: return "float";
    case ParamKind::String: return "string";
    case ParamKind::Enum: return "enum";
    case ParamKind::FloatList: return "float list";
    case ParamKind::IntList: return "int list";
    case ParamKind::StringList: return "string list";
  }
  return "?";
}

namespace {

std::string float_text(double v) {
  if (v == 0) return "0";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, res.ptr);
}

template <class T, class F>
std::string list_text(const std::vector<T>& v, F each) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + each(v[i]);
  return s + "]";
}

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::optional<double> parse_float(const std::string& text) {
  std::string t = trim(text);
  if (t.empty()) return std::nullopt;
  if (t == ".inf" || t == "inf") return HUGE_VAL;
  if (t == "-.inf" || t == "-inf") return -HUGE_VAL;
  double v;
  auto first = t.data() + (t[0] == '+' ? 1 : 0);
  if (first != t.data() && t.size() > 1 && (t[1] == '-' || t[1] == '+')) return std::nullopt;  // "+-1"
  auto res = std::from_chars(first, t.data() + t.size(), v);
  if (res.ec != std::errc() || res.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_int(const std::string& text) {
  std::string t = trim(text);
  std::int64_t v;
  auto first = t.data() + (!t.empty() && t[0] == '+' ? 1 : 0);
  if (first != t.data() && t.size() > 1 && (t[1] == '-' || t[1] == '+')) return std::nullopt;  // "+-1"
  auto res = std::from_chars(first, t.data() + t.size(), v);
  if (!t.empty() && res.ec == std::errc() && res.ptr == t.data() + t.size()) return v;
  // "3.0" or "1e3" are accepted when they are whole numbers
  auto f = parse_float(t);
  if (f && std::isfinite(*f) && *f == std::floor(*f) && std::abs(*f) < 9e15) return static_cast<std::int64_t>(*f);
  return std::nullopt;
}

std::vector<std::string> split_list(const std::string& text) {
  std::string t = trim(text);
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  std::vector<std::string> out;
  if (trim(t).empty()) return out;
  std::stringstream ss(t);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(trim(item));
  return out;
}

}  // namespace

std::string param_text(const ParamValue& value) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return float_text(d); }
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(const std::vector<double>& v) const { return list_text(v, float_text); }
    std::string operator()(const std::vector<std::int64_t>& v) const {
      return list_text(v, [](std::int64_t i) { return std::to_string(i); });
    }
    std::string operator()(const std::vector<std::string>& v) const {
      return list_text(v, [](const std::string& s) { return s; });
    }
  };
  return std::visit(V{}, value);
}

std::optional<std::string> check_param(const ParamSpec& spec, const ParamValue& value) {
  auto out_of_range = [&](double v) -> std::optional<std::string> {
    if (spec.range.min && v < *spec.range.min) return "is below " + float_text(*spec.range.min);
    if (spec.range.max && v > *spec.range.max) return "is above " + float_text(*spec.range.max);
    return std::nullopt;
  };
  switch (spec.kind) {
    case ParamKind::Bool:
      if (!std::holds_alternative<bool>(value)) return "must be true or false";
      return std::nullopt;
    case ParamKind::Int:
      if (!std::holds_alternative<std::int64_t>(value)) return "must be a whole number";
      return out_of_range(static_cast<double>(std::get<std::int64_t>(value)));
    case ParamKind::Float:
      if (!std::holds_alternative<double>(value)) return "must be a number";
      if (std::isnan(std::get<double>(value))) return "must not be NaN";
      return out_of_range(std::get<double>(value));
    case ParamKind::String:
      if (!std::holds_alternative<std::string>(value)) return "must be a string";
      return std::nullopt;
    case ParamKind::Enum: {
      if (!std::holds_alternative<std::string>(value)) return "must be a string";
      for (const auto& c : spec.choices)
        if (c == std::get<std::string>(value)) return std::nullopt;
      std::string all;
      for (const auto& c : spec.choices) all += (all.empty() ? "" : ", ") + c;
      return "is not one of " + all;
    }
    case ParamKind::FloatList:
      if (!std::holds_alternative<std::vector<double>>(value)) return "must be a list of numbers";
      for (double v : std::get<std::vector<double>>(value))
        if (auto e = out_of_range(v)) return "has an element that " + *e;
      return std::nullopt;
    case ParamKind::IntList:
      if (!std::holds_alternative<std::vector<std::int64_t>>(value)) return "must be a list of whole numbers";
      for (auto v : std::get<std::vector<std::int64_t>>(value))
        if (auto e = out_of_range(static_cast<double>(v))) return "has an element that " + *e;
      return std::nullopt;
    case ParamKind::StringList:
      if (!std::holds_alternative<std::vector<std::string>>(value)) return "must be a list of strings";
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<ParamValue> parse_param(const ParamSpec& spec, const std::string& text, std::string& error) {
  std::string t = trim(text);
  switch (spec.kind) {
    case ParamKind::Bool:
      if (t == "true" || t == "True" || t == "yes" || t == "on") return ParamValue(true);
      if (t == "false" || t == "False" || t == "no" || t == "off") return ParamValue(false);
      error = "'" + t + "' is not true or false";
      return std::nullopt;
    case ParamKind::Int:
      if (auto v = parse_int(t)) return ParamValue(*v);
      error = "'" + t + "' is not a whole number";
      return std::nullopt;
    case ParamKind::Float:
      if (auto v = parse_float(t)) return ParamValue(*v);
      error = "'" + t + "' is not a number";
      return std::nullopt;
    case ParamKind::String:
    case ParamKind::Enum:
      return ParamValue(t);
    case ParamKind::FloatList: {
      std::vector<double> out;
      for (const auto& item : split_list(t)) {
        auto v = parse_float(item);
        if (!v) {
          error = "list element '" + item + "' is not a number";
          return std::nullopt;
        }
        out.push_back(*v);
      }
      return ParamValue(out);
    }
    case ParamKind::IntList: {
      std::vector<std::int64_t> out;
      for (const auto& item : split_list(t)) {
        auto v = parse_int(item);
        if (!v) {
          error = "list element '" + item + "' is not a whole number";
          return std::nullopt;
        }
        out.push_back(*v);
      }
      return ParamValue(out);
    }
    case ParamKind::StringList:
      return ParamValue(split_list(t));
  }
  return std::nullopt;
}

}  // namespace mf
