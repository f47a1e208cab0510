// framework/param.cpp: canonical printing, parsing from YAML/command-line text, range and kind checks.
#include "framework/param.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

namespace mf {
namespace {

ParamSpec spec(ParamKind kind, Range range = {}, std::vector<std::string> choices = {}) {
  ParamSpec s;
  s.name = "p";
  s.kind = kind;
  s.range = range;
  s.choices = std::move(choices);
  return s;
}

ParamValue parsed(const ParamSpec& s, const std::string& text) {
  std::string error;
  auto v = parse_param(s, text, error);
  INFO("text '" << text << "': " << error);
  REQUIRE(v);
  CHECK(error.empty());
  return *v;
}

std::string parse_error(const ParamSpec& s, const std::string& text) {
  std::string error;
  auto v = parse_param(s, text, error);
  INFO("text '" << text << "'");
  CHECK_FALSE(v);
  return error;
}

}  // namespace

TEST_CASE("floats print in their shortest round-trip form", "[param]") {
  CHECK(param_text(1.0) == "1");
  CHECK(param_text(0.1) == "0.1");
  CHECK(param_text(-2.5) == "-2.5");
  CHECK(param_text(1e-7) == "1e-07");
  CHECK(param_text(123456789.0) == "123456789");
  CHECK(param_text(1.0 / 3.0) == "0.3333333333333333");
  CHECK(param_text(-0.0) == "0");
  CHECK(param_text(0.0) == "0");
}

TEST_CASE("every printed float parses back to the same double", "[param]") {
  const auto s = spec(ParamKind::Float);
  for (double v : {1.0, 0.1, 1.0 / 3.0, 1e-300, 6.02214076e23, -123.456, 5e-324, 1.7976931348623157e308}) {
    auto back = parsed(s, param_text(v));
    CHECK(std::get<double>(back) == v);
  }
}

TEST_CASE("other kinds print canonically", "[param]") {
  CHECK(param_text(true) == "true");
  CHECK(param_text(false) == "false");
  CHECK(param_text(std::int64_t{-42}) == "-42");
  CHECK(param_text(std::string("sad")) == "sad");
  CHECK(param_text(std::vector<double>{1, 2.5, 0.1}) == "[1, 2.5, 0.1]");
  CHECK(param_text(std::vector<std::int64_t>{64, 64, 32}) == "[64, 64, 32]");
  CHECK(param_text(std::vector<std::string>{"a", "b"}) == "[a, b]");
  CHECK(param_text(std::vector<double>{}) == "[]");
}

TEST_CASE("one, one point zero and 1e0 parse to the same float", "[param]") {
  const auto s = spec(ParamKind::Float);
  CHECK(std::get<double>(parsed(s, "1")) == 1.0);
  CHECK(std::get<double>(parsed(s, "1.0")) == 1.0);
  CHECK(std::get<double>(parsed(s, "1e0")) == 1.0);
  CHECK(std::get<double>(parsed(s, "+1")) == 1.0);
  CHECK(std::get<double>(parsed(s, " 1.000 ")) == 1.0);
  CHECK(param_text(parsed(s, "1e0")) == "1");
}

TEST_CASE("infinities are written the YAML way or plainly", "[param]") {
  const auto s = spec(ParamKind::Float);
  CHECK(std::get<double>(parsed(s, ".inf")) == std::numeric_limits<double>::infinity());
  CHECK(std::get<double>(parsed(s, "-.inf")) == -std::numeric_limits<double>::infinity());
  CHECK(std::get<double>(parsed(s, "inf")) == std::numeric_limits<double>::infinity());
}

TEST_CASE("text that is not a number is refused with the offending text", "[param]") {
  const auto s = spec(ParamKind::Float);
  CHECK(parse_error(s, "abc") == "'abc' is not a number");
  CHECK(parse_error(s, "1.5mm") == "'1.5mm' is not a number");
  CHECK(parse_error(s, "") == "'' is not a number");
  CHECK(parse_error(s, "+") == "'+' is not a number");
  CHECK(parse_error(s, "+-1") == "'+-1' is not a number");
  CHECK(parse_error(s, "++1") == "'++1' is not a number");
}

TEST_CASE("ints accept whole numbers written as floats and refuse fractions", "[param]") {
  const auto s = spec(ParamKind::Int);
  CHECK(std::get<std::int64_t>(parsed(s, "3")) == 3);
  CHECK(std::get<std::int64_t>(parsed(s, "-7")) == -7);
  CHECK(std::get<std::int64_t>(parsed(s, "3.0")) == 3);
  CHECK(std::get<std::int64_t>(parsed(s, "1e3")) == 1000);
  CHECK(std::get<std::int64_t>(parsed(s, "+5")) == 5);
  CHECK(parse_error(s, "3.5") == "'3.5' is not a whole number");
  CHECK(parse_error(s, "three") == "'three' is not a whole number");
  CHECK(parse_error(s, "+-5") == "'+-5' is not a whole number");
  CHECK(parse_error(s, ".inf") == "'.inf' is not a whole number");
}

TEST_CASE("bools accept the YAML spellings of true and false", "[param]") {
  const auto s = spec(ParamKind::Bool);
  for (const char* t : {"true", "True", "yes", "on"}) CHECK(std::get<bool>(parsed(s, t)) == true);
  for (const char* t : {"false", "False", "no", "off"}) CHECK(std::get<bool>(parsed(s, t)) == false);
  CHECK(parse_error(s, "1") == "'1' is not true or false");
}

TEST_CASE("lists parse from brackets or plain commas", "[param]") {
  const auto f = spec(ParamKind::FloatList);
  CHECK(std::get<std::vector<double>>(parsed(f, "[1, 2.5, 1e0]")) == std::vector<double>{1, 2.5, 1});
  CHECK(std::get<std::vector<double>>(parsed(f, "1,2")) == std::vector<double>{1, 2});
  CHECK(std::get<std::vector<double>>(parsed(f, "[]")).empty());
  CHECK(parse_error(f, "[1, x]") == "list element 'x' is not a number");
  const auto i = spec(ParamKind::IntList);
  CHECK(std::get<std::vector<std::int64_t>>(parsed(i, "[64, 64, 32]")) == std::vector<std::int64_t>{64, 64, 32});
  CHECK(parse_error(i, "[64, 6.5]") == "list element '6.5' is not a whole number");
  const auto s = spec(ParamKind::StringList);
  CHECK(std::get<std::vector<std::string>>(parsed(s, "[a, b c]")) == std::vector<std::string>{"a", "b c"});
}

TEST_CASE("strings and enums keep their text, trimmed", "[param]") {
  CHECK(std::get<std::string>(parsed(spec(ParamKind::String), "  hello world ")) == "hello world");
  CHECK(std::get<std::string>(parsed(spec(ParamKind::Enum, {}, {"a", "b"}), "b")) == "b");
}

TEST_CASE("range checks name the violated bound", "[param]") {
  const auto s = spec(ParamKind::Float, in_range(0.5, 10));
  CHECK_FALSE(check_param(s, 0.5));
  CHECK_FALSE(check_param(s, 10.0));
  CHECK(check_param(s, 0.25) == std::optional<std::string>("is below 0.5"));
  CHECK(check_param(s, 11.0) == std::optional<std::string>("is above 10"));
  CHECK(check_param(s, std::nan("")) == std::optional<std::string>("must not be NaN"));
  const auto i = spec(ParamKind::Int, at_least(1));
  CHECK(check_param(i, std::int64_t{0}) == std::optional<std::string>("is below 1"));
  const auto l = spec(ParamKind::IntList, in_range(1, 1024));
  CHECK_FALSE(check_param(l, std::vector<std::int64_t>{1, 1024}));
  CHECK(check_param(l, std::vector<std::int64_t>{4, 0}) == std::optional<std::string>("has an element that is below 1"));
  const auto m = spec(ParamKind::Float, at_most(-1));
  CHECK(check_param(m, 0.0) == std::optional<std::string>("is above -1"));
}

TEST_CASE("kind checks refuse a value of another kind", "[param]") {
  CHECK(check_param(spec(ParamKind::Float), std::int64_t{1}) == std::optional<std::string>("must be a number"));
  CHECK(check_param(spec(ParamKind::Int), 1.0) == std::optional<std::string>("must be a whole number"));
  CHECK(check_param(spec(ParamKind::Bool), std::string("x")) == std::optional<std::string>("must be true or false"));
  CHECK(check_param(spec(ParamKind::String), true) == std::optional<std::string>("must be a string"));
  CHECK(check_param(spec(ParamKind::FloatList), 1.0) == std::optional<std::string>("must be a list of numbers"));
}

TEST_CASE("enum checks list the allowed choices", "[param]") {
  const auto s = spec(ParamKind::Enum, {}, {"add", "subtract"});
  CHECK_FALSE(check_param(s, std::string("add")));
  CHECK(check_param(s, std::string("pow")) == std::optional<std::string>("is not one of add, subtract"));
}

TEST_CASE("kind names are the words used in messages", "[param]") {
  CHECK(std::string(kind_name(ParamKind::Float)) == "float");
  CHECK(std::string(kind_name(ParamKind::Int)) == "int");
  CHECK(std::string(kind_name(ParamKind::IntList)) == "int list");
  CHECK(std::string(kind_name(ParamKind::Enum)) == "enum");
}

}  // namespace mf
