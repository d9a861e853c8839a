#include "engine/visit/visitor_registry.hpp"

namespace asbuilt {

Result<const VisitorEntry*> FindVisitor(std::span<const VisitorEntry> table,
                                        std::string_view name) {
  std::string names;
  for (const VisitorEntry& entry : table) {
    if (entry.name == name) return &entry;
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
  }
  return Status::NotFound("no visitor '" + std::string(name) + "' (known: " + names + ")");
}

Result<std::unique_ptr<Visitor>> MakeVisitor(const VisitorEntry& entry,
                                             const ParameterTexts& texts) {
  const std::string context = "visitor " + std::string(entry.name);
  auto values = ParseParameters(entry.parameters, texts);
  if (!values.ok()) return values.status().WithContext(context);
  auto visitor = entry.factory(*values);
  if (!visitor.ok()) return visitor.status().WithContext(context);
  return visitor;
}

Result<std::unique_ptr<Visitor>> MakeVisitor(std::span<const VisitorEntry> table,
                                             std::string_view name, const ParameterTexts& texts) {
  ASBUILT_ASSIGN_OR_RETURN(const VisitorEntry* entry, FindVisitor(table, name));
  return MakeVisitor(*entry, texts);
}

}  // namespace asbuilt
