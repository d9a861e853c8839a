#include "engine/visitor_registry.hpp"

#include <charconv>

namespace asbuilt {

std::string VisitorParameters::Text(const std::string& key, std::string fallback) const {
  const auto found = values_.find(key);
  return found == values_.end() ? fallback : found->second;
}

Result<long> VisitorParameters::Integer(const std::string& key, long fallback, long min,
                                        long max) const {
  const auto found = values_.find(key);
  if (found == values_.end()) return fallback;
  long value = 0;
  const std::string& text = found->second;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < min || value > max)
    return Status::InvalidArgument("parameter " + key + " = '" + text + "' is not an integer in [" +
                                   std::to_string(min) + ", " + std::to_string(max) + "]");
  return value;
}

Result<double> VisitorParameters::Number(const std::string& key, double fallback, double min,
                                         double max) const {
  const auto found = values_.find(key);
  if (found == values_.end()) return fallback;
  double value = 0;
  const std::string& text = found->second;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !(value >= min) ||
      !(value <= max))
    return Status::InvalidArgument("parameter " + key + " = '" + text + "' is not a number in [" +
                                   std::to_string(min) + ", " + std::to_string(max) + "]");
  return value;
}

Status VisitorParameters::OnlyKeys(std::initializer_list<std::string_view> known) const {
  for (const auto& [key, value] : values_) {
    bool listed = false;
    for (std::string_view name : known)
      listed = listed || name == key;
    if (!listed) {
      std::string names;
      for (std::string_view name : known)
        names += (names.empty() ? "" : ", ") + std::string(name);
      return Status::InvalidArgument("unknown parameter '" + key + "' (known: " + names + ")");
    }
  }
  return Status::Ok();
}

Result<const VisitorEntry*> FindVisitor(std::span<const VisitorEntry> table,
                                        std::string_view name) {
  std::string names;
  for (const VisitorEntry& entry : table) {
    if (entry.name == name) return &entry;
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
  }
  return Status::NotFound("no visitor '" + std::string(name) + "' (known: " + names + ")");
}

Result<std::unique_ptr<Visitor>> MakeVisitor(std::span<const VisitorEntry> table,
                                             std::string_view name,
                                             const VisitorParameters& parameters) {
  ASBUILT_ASSIGN_OR_RETURN(const VisitorEntry* entry, FindVisitor(table, name));
  return entry->factory(parameters);
}

}  // namespace asbuilt
