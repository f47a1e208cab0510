// The port-value interface: any type with a stable name, a content digest, a codec and a summary.
#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "framework/bytes.h"
#include "framework/digest.h"

namespace mf {

/// A named number a value exposes to reports, ablation tables and param bindings.
struct NamedNumber {
  std::string name;
  double value = 0.0;
  std::string unit;
};

/// Base of every value passed between nodes. Values are immutable once published.
class Value {
 public:
  virtual ~Value() = default;
  /// The registered type name, e.g. "image".
  virtual std::string_view type_name() const = 0;
  /// Content digest over the decoded data (never file bytes); stable across runs and machines.
  virtual Digest digest() const = 0;
  /// Serialises the value for the cache; the registered decoder reads it back.
  virtual void encode(ByteWriter& out) const = 0;
  /// One-line human summary for logs.
  virtual std::string summary() const = 0;
  /// Numbers shown in reports and comparison tables and available to param bindings.
  virtual std::vector<NamedNumber> numbers() const { return {}; }
  /// Rows of a tabular value (first row = header), written as CSV in comparisons. Empty if not a table.
  virtual std::vector<std::vector<std::string>> rows() const { return {}; }
};

using ValuePtr = std::shared_ptr<const Value>;

}  // namespace mf
