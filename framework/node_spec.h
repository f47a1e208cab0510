// Declaring a node type once: typed ports and params bound to struct members, plus one pure run function.
#pragma once
#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "framework/context.h"
#include "framework/error.h"
#include "framework/param.h"
#include "framework/value.h"

namespace mf {

struct PortSpec {
  std::string name;
  std::string type;  ///< registered value type name
  bool required = true;
  std::string doc;
};

/// The type-erased form the framework schedules. Built by NodeSpec; plugins use the same builder.
struct NodeType {
  std::string id;
  int version = 1;
  std::string doc;
  std::vector<PortSpec> inputs, outputs;
  std::vector<ParamSpec> params;
  /// Inputs by port index (null for an absent optional), params by declaration order (already validated).
  std::function<std::vector<ValuePtr>(const std::vector<ValuePtr>&, const std::vector<ParamValue>&,
                                      const Context&)>
      run;
  /// Cross-param check; returns an error or empty (message, help). Run at graph load time with known[i]
  /// false for params bound to an upstream value (they hold their default then), and again before the
  /// node runs with every value known (`known` empty = all known).
  std::function<std::pair<std::string, std::string>(const std::vector<ParamValue>& values,
                                                     const std::vector<bool>& known)>
      check;
};

/// What a two-argument check is told: whether a param's value is known yet. At graph load time a param
/// bound to an upstream output is not (the struct holds its default); before the node runs, all are.
template <class P>
class KnownParams {
 public:
  KnownParams(const P& params, std::vector<const void*> unknown) : params_(params), unknown_(std::move(unknown)) {}
  template <class M>
  bool operator()(M P::*member) const {
    const void* address = &(params_.*member);
    return std::find(unknown_.begin(), unknown_.end(), address) == unknown_.end();
  }

 private:
  const P& params_;
  std::vector<const void*> unknown_;  ///< addresses of the unknown members in params_
};

namespace detail {
template <class M> struct ParamTraits;
template <> struct ParamTraits<bool> { static constexpr ParamKind kind = ParamKind::Bool; };
template <> struct ParamTraits<int> { static constexpr ParamKind kind = ParamKind::Int; };
template <> struct ParamTraits<std::int64_t> { static constexpr ParamKind kind = ParamKind::Int; };
template <> struct ParamTraits<double> { static constexpr ParamKind kind = ParamKind::Float; };
template <> struct ParamTraits<std::string> { static constexpr ParamKind kind = ParamKind::String; };
template <> struct ParamTraits<std::vector<double>> { static constexpr ParamKind kind = ParamKind::FloatList; };
template <> struct ParamTraits<std::vector<int>> { static constexpr ParamKind kind = ParamKind::IntList; };
template <> struct ParamTraits<std::vector<std::string>> { static constexpr ParamKind kind = ParamKind::StringList; };

template <class M>
ParamValue to_param(const M& m) {
  if constexpr (std::is_same_v<M, int>) return static_cast<std::int64_t>(m);
  else if constexpr (std::is_same_v<M, std::vector<int>>) return std::vector<std::int64_t>(m.begin(), m.end());
  else return m;
}
template <class M>
M from_param(const ParamValue& v) {
  if constexpr (std::is_same_v<M, int>) return static_cast<int>(std::get<std::int64_t>(v));
  else if constexpr (std::is_same_v<M, std::vector<int>>) {
    const auto& l = std::get<std::vector<std::int64_t>>(v);
    return std::vector<int>(l.begin(), l.end());
  } else return std::get<M>(v);
}
template <class T> struct PortPointee;
template <class T> struct PortPointee<std::shared_ptr<const T>> { using type = T; };
}  // namespace detail

/// Builder: `NodeSpec<In, Out, Params>("domain.verb", version).doc(..).input(..).output(..).param(..)`.
/// In/Out are structs of `std::shared_ptr<const T>` members, T having `static constexpr const char*
/// kTypeName`; Params is a struct whose member initialisers are the defaults.
template <class In, class Out, class P>
class NodeSpec {
 public:
  using RunFn = Out (*)(const In&, const P&, const Context&);

  NodeSpec(std::string id, int version) {
    type_.id = std::move(id);
    type_.version = version;
  }
  NodeSpec& doc(std::string text) {
    type_.doc = std::move(text);
    return *this;
  }
  template <class M>
  NodeSpec& input(std::string name, M In::*member, std::string doc) {
    return add_input(std::move(name), member, true, std::move(doc));
  }
  template <class M>
  NodeSpec& optional_input(std::string name, M In::*member, std::string doc) {
    return add_input(std::move(name), member, false, std::move(doc));
  }
  template <class M>
  NodeSpec& output(std::string name, M Out::*member, std::string doc) {
    using T = typename detail::PortPointee<M>::type;
    type_.outputs.push_back({std::move(name), T::kTypeName, true, std::move(doc)});
    const std::size_t index = outputs_.size();
    outputs_.push_back([member, index](const Out& out, std::vector<ValuePtr>& v) { v[index] = out.*member; });
    return *this;
  }
  /// A param whose kind follows the member's type; `unit` is free text ("" = dimensionless).
  template <class M>
  NodeSpec& param(std::string name, M P::*member, std::string unit, Range range, std::string doc) {
    ParamSpec s;
    s.name = std::move(name);
    s.kind = detail::ParamTraits<M>::kind;
    s.default_value = detail::to_param(P{}.*member);
    s.unit = std::move(unit);
    s.range = range;
    s.doc = std::move(doc);
    return add_param(std::move(s), member);
  }
  /// A string param restricted to `choices`.
  NodeSpec& choice(std::string name, std::string P::*member, std::vector<std::string> choices, std::string doc) {
    ParamSpec s;
    s.name = std::move(name);
    s.kind = ParamKind::Enum;
    s.default_value = P{}.*member;
    s.choices = std::move(choices);
    s.doc = std::move(doc);
    return add_param(std::move(s), member);
  }
  /// Check across params; return an Error-like pair {message, help}, or {"", ""} when fine. It runs at
  /// graph load time, where a param bound to an upstream value holds its default, and again before the
  /// node runs; a check that reads a number or bool param a graph may bind takes KnownParams as well.
  NodeSpec& check(std::function<std::pair<std::string, std::string>(const P&)> fn) {
    check_ = [fn = std::move(fn)](const P& p, const KnownParams<P>&) { return fn(p); };
    return *this;
  }
  /// The same, told which params are known: skip a comparison while `known(&P::member)` is false.
  NodeSpec& check(std::function<std::pair<std::string, std::string>(const P&, const KnownParams<P>&)> fn) {
    check_ = std::move(fn);
    return *this;
  }
  /// Binds the pure run function and returns the type-erased node type.
  NodeType run(RunFn fn) const {
    NodeType t = type_;
    auto ins = inputs_;
    auto outs = outputs_;
    auto sets = setters_;
    const std::size_t n_out = outputs_.size();
    if (check_)
      t.check = [fn = check_, sets, addresses = addresses_](const std::vector<ParamValue>& values,
                                                              const std::vector<bool>& known) {
        P p{};
        std::vector<const void*> unknown;
        for (std::size_t i = 0; i < sets.size(); ++i) {
          sets[i](p, values[i]);
          if (i < known.size() && !known[i]) unknown.push_back(addresses[i](p));
        }
        return fn(p, KnownParams<P>(p, std::move(unknown)));
      };
    t.run = [fn, ins, outs, sets, n_out, id = t.id](const std::vector<ValuePtr>& in_values,
                                                   const std::vector<ParamValue>& params, const Context& ctx) {
      In in{};
      for (std::size_t i = 0; i < ins.size(); ++i) ins[i](in, in_values[i]);
      P p{};
      for (std::size_t i = 0; i < sets.size(); ++i) sets[i](p, params[i]);
      Out out = fn(in, p, ctx);
      std::vector<ValuePtr> result(n_out);
      for (const auto& o : outs) o(out, result);
      for (std::size_t i = 0; i < n_out; ++i)
        if (!result[i]) throw Error("node '" + id + "' produced no value on output " + std::to_string(i),
                                    "this is a bug in the node's run function");
      return result;
    };
    return t;
  }

 private:
  template <class M>
  NodeSpec& add_input(std::string name, M In::*member, bool required, std::string doc) {
    using T = typename detail::PortPointee<M>::type;
    type_.inputs.push_back({std::move(name), T::kTypeName, required, std::move(doc)});
    inputs_.push_back([member](In& in, const ValuePtr& v) {
      in.*member = std::dynamic_pointer_cast<const T>(v);
    });
    return *this;
  }
  template <class M>
  NodeSpec& add_param(ParamSpec s, M P::*member) {
    type_.params.push_back(std::move(s));
    setters_.push_back([member](P& p, const ParamValue& v) { p.*member = detail::from_param<M>(v); });
    addresses_.push_back([member](const P& p) -> const void* { return &(p.*member); });
    return *this;
  }

  NodeType type_;
  std::vector<std::function<void(In&, const ValuePtr&)>> inputs_;
  std::vector<std::function<void(const Out&, std::vector<ValuePtr>&)>> outputs_;
  std::vector<std::function<void(P&, const ParamValue&)>> setters_;
  std::vector<std::function<const void*(const P&)>> addresses_;  ///< of each param's member, for KnownParams
  std::function<std::pair<std::string, std::string>(const P&, const KnownParams<P>&)> check_;
};

}  // namespace mf
