// Named numbers with units (metrics, estimated parameters) and small tables.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "framework/value.h"

namespace mf {

class Scalars final : public Value {
 public:
  static constexpr const char* kTypeName = "scalars";
  std::vector<NamedNumber> entries;

  Scalars& set(std::string name, double value, std::string unit = {});
  std::optional<double> get(const std::string& name) const;

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  std::vector<NamedNumber> numbers() const override { return entries; }
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

/// A table of text cells with a header row (numbers formatted in shortest round-trip form).
class Table final : public Value {
 public:
  static constexpr const char* kTypeName = "table";
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> cells;  ///< one vector per row, columns.size() each

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  std::vector<std::vector<std::string>> rows() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

}  // namespace mf
