// Visitor registry: names → descriptions → factories, in one explicit table.
//
// Owns: the shape of a registry entry, the text parameters a factory reads (as the CLI or a
// query gives them) and lookup by name. The table itself is a plain array where the visitors
// live (algorithms/visitor_table.hpp for the papers' algorithms), with no static-initialiser
// self-registration: the table is the list.
// Thread-safety: immutable tables and pure functions.
#pragma once

#include <initializer_list>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "engine/visitor.hpp"

namespace asbuilt {

// Parameters by name, as text ("window" → "7"). Readers fail with kInvalidArgument naming the
// parameter and the accepted range.
class VisitorParameters {
 public:
  VisitorParameters() = default;
  VisitorParameters(std::initializer_list<std::pair<const std::string, std::string>> values)
      : values_(values) {}
  void Set(std::string key, std::string value) { values_[std::move(key)] = std::move(value); }

  std::string Text(const std::string& key, std::string fallback) const;
  Result<long> Integer(const std::string& key, long fallback, long min, long max) const;
  Result<double> Number(const std::string& key, double fallback, double min, double max) const;
  // kInvalidArgument naming the first key not in `known`.
  Status OnlyKeys(std::initializer_list<std::string_view> known) const;

 private:
  std::map<std::string, std::string> values_;
};

using VisitorFactory = Result<std::unique_ptr<Visitor>> (*)(const VisitorParameters& parameters);

struct VisitorEntry {
  std::string_view name;
  std::string_view description;
  VisitorFactory factory;
};

// The entry called `name`; kNotFound lists the names of the table.
Result<const VisitorEntry*> FindVisitor(std::span<const VisitorEntry> table, std::string_view name);

// Looks `name` up and builds the visitor with `parameters`.
Result<std::unique_ptr<Visitor>> MakeVisitor(std::span<const VisitorEntry> table,
                                             std::string_view name,
                                             const VisitorParameters& parameters);

}  // namespace asbuilt
