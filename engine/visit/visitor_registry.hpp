// Visitor registry: names → descriptions, declared parameters and factories, in one explicit
// table.
//
// Owns: the shape of a registry entry and lookup by name. An entry declares its parameters once
// (engine/jobs/parameters.hpp); MakeVisitor validates the caller's text values against that
// declaration and hands the factory typed values, so the CLI's options (generated from the
// declaration), the query API's listing and the factory cannot disagree. The table itself is a
// plain array where the visitors live (algorithms/visitor_table.hpp for the papers'
// algorithms), with no static-initialiser self-registration: the table is the list. A visitor's
// file pair defines its entry; the table lists the entries.
// Thread-safety: immutable tables and pure functions.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "engine/jobs/parameters.hpp"
#include "engine/visit/visitor.hpp"

namespace asbuilt {

// Builds a visitor from validated values of its entry's declaration. It may refuse combinations
// a declaration cannot state (an even window) with kInvalidArgument naming the parameter.
using VisitorFactory = Result<std::unique_ptr<Visitor>> (*)(const ParameterValues& values);

class ScanReader;

// A line about a scan's finished output layer, read from it, for the command's report ("1200
// points flagged mixed (0.3 % of 400000)"); kCorruption etc. from the reads.
using VisitorSummary = Result<std::string> (*)(ScanReader& reader, const LayerInfo& layer);

struct VisitorEntry {
  std::string_view name;
  std::string_view description;  // one line; the CLI's command summary and the API's listing
  std::span<const ParameterSpec> parameters;
  VisitorFactory factory = nullptr;
  VisitorSummary summary = nullptr;  // optional
};

// The entry called `name`; kNotFound lists the names of the table.
Result<const VisitorEntry*> FindVisitor(std::span<const VisitorEntry> table, std::string_view name);

// Validates `texts` against the entry's declaration (errors name the visitor, the parameter and
// what it accepts) and builds the visitor.
Result<std::unique_ptr<Visitor>> MakeVisitor(const VisitorEntry& entry,
                                             const ParameterTexts& texts);

// Looks `name` up and builds it.
Result<std::unique_ptr<Visitor>> MakeVisitor(std::span<const VisitorEntry> table,
                                             std::string_view name, const ParameterTexts& texts);

}  // namespace asbuilt
