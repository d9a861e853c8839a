#include "engine/jobs/parameters.hpp"

#include <cassert>
#include <charconv>
#include <cmath>

namespace asbuilt {
namespace {

// Shortest text that reads back as `value`, without an exponent where that stays short
// ("0.0001", "1073741824", not "1e-04").
std::string NumberText(double value) {
  char text[64];
  const double size = std::abs(value);
  const bool plain = value == 0 || (size >= 1e-6 && size < 1e16);
  const auto end = plain ? std::to_chars(text, text + sizeof text, value, std::chars_format::fixed)
                         : std::to_chars(text, text + sizeof text, value);
  return std::string(text, end.ptr);
}

// One value of an integer or number parameter, in its range.
bool ParseOne(const ParameterSpec& spec, std::string_view text, long& integer, double& number) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (spec.type == ParameterType::kInteger) {
    const auto [end, error] = std::from_chars(first, last, integer);
    return error == std::errc() && end == last && double(integer) >= spec.min &&
           double(integer) <= spec.max;
  }
  const auto [end, error] = std::from_chars(first, last, number);
  // Written so that NaN fails both comparisons.
  return error == std::errc() && end == last && number >= spec.min && number <= spec.max;
}

// The values of an integer or number parameter: exactly `count`, comma-separated.
bool ParseValues(const ParameterSpec& spec, std::string_view text, std::vector<long>& integers,
                 std::vector<double>& numbers) {
  integers.clear();
  numbers.clear();
  for (std::uint32_t i = 0; i < spec.count; ++i) {
    const std::size_t comma = i + 1 < spec.count ? text.find(',') : std::string_view::npos;
    if (i + 1 < spec.count && comma == std::string_view::npos) return false;
    long integer = 0;
    double number = 0;
    if (!ParseOne(spec, text.substr(0, comma), integer, number)) return false;
    integers.push_back(integer);
    numbers.push_back(spec.type == ParameterType::kInteger ? double(integer) : number);
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
  }
  return true;
}

bool ParseFlag(std::string_view text, bool& flag) {
  if (text != "true" && text != "1" && text != "false" && text != "0") return false;
  flag = text == "true" || text == "1";
  return true;
}

}  // namespace

std::string_view ParameterTypeName(ParameterType type) {
  switch (type) {
    case ParameterType::kInteger:
      return "integer";
    case ParameterType::kNumber:
      return "number";
    case ParameterType::kChoice:
      return "choice";
    case ParameterType::kFlag:
      return "flag";
  }
  return "number";
}

std::vector<std::string_view> ChoiceNames(const ParameterSpec& spec) {
  std::vector<std::string_view> names;
  std::string_view rest = spec.choices;
  while (!rest.empty()) {
    const std::size_t bar = rest.find('|');
    names.push_back(rest.substr(0, bar));
    rest = bar == std::string_view::npos ? std::string_view() : rest.substr(bar + 1);
  }
  return names;
}

std::string DescribeAccepted(const ParameterSpec& spec) {
  switch (spec.type) {
    case ParameterType::kChoice: {
      std::string names;
      for (std::string_view name : ChoiceNames(spec))
        names += (names.empty() ? "" : ", ") + std::string(name);
      return "one of " + names;
    }
    case ParameterType::kFlag:
      return "true or false";
    case ParameterType::kInteger:
    case ParameterType::kNumber:
      break;
  }
  const bool integer = spec.type == ParameterType::kInteger;
  const std::string range = " in [" + NumberText(spec.min) + ", " + NumberText(spec.max) + "]";
  if (spec.count == 1) return (integer ? "an integer" : "a number") + range;
  return std::to_string(spec.count) + (integer ? " integers" : " numbers") + range +
         ", separated by commas";
}

Status CheckParameterText(const ParameterSpec& spec, std::string_view text) {
  bool valid = false;
  switch (spec.type) {
    case ParameterType::kChoice:
      for (std::string_view name : ChoiceNames(spec))
        valid = valid || name == text;
      break;
    case ParameterType::kFlag: {
      bool flag = false;
      valid = ParseFlag(text, flag);
      break;
    }
    case ParameterType::kInteger:
    case ParameterType::kNumber: {
      std::vector<long> integers;
      std::vector<double> numbers;
      valid = ParseValues(spec, text, integers, numbers);
      break;
    }
  }
  if (valid) return Status::Ok();
  return Status::InvalidArgument("'" + std::string(text) + "' is not " + DescribeAccepted(spec));
}

Result<ParameterValues> ParseParameters(std::span<const ParameterSpec> specs,
                                        const ParameterTexts& texts) {
  for (const auto& [key, text] : texts.values()) {
    bool known = false;
    for (const ParameterSpec& spec : specs)
      known = known || spec.name == key;
    if (known) continue;
    std::string names;
    for (const ParameterSpec& spec : specs)
      names += (names.empty() ? "" : ", ") + std::string(spec.name);
    return Status::InvalidArgument("unknown parameter '" + key +
                                   "' (known: " + (names.empty() ? "none" : names) + ")");
  }
  ParameterValues values;
  for (const ParameterSpec& spec : specs) {
    ParameterValues::Value value;
    value.spec = &spec;
    const auto given = texts.values().find(std::string(spec.name));
    value.given = given != texts.values().end();
    const std::string_view text = value.given ? std::string_view(given->second) : spec.default_text;
    if (!text.empty() || value.given) {
      const Status checked = CheckParameterText(spec, text);
      if (!checked.ok())
        return Status::InvalidArgument("parameter " + std::string(spec.name) + ": " +
                                       checked.message());
      if (spec.type == ParameterType::kChoice) value.choice = std::string(text);
      if (spec.type == ParameterType::kFlag) ParseFlag(text, value.flag);
      if (spec.type == ParameterType::kInteger || spec.type == ParameterType::kNumber)
        ParseValues(spec, text, value.integers, value.numbers);
    }
    values.values_.push_back(std::move(value));
  }
  return values;
}

const ParameterValues::Value& ParameterValues::Find(std::string_view name,
                                                    ParameterType type) const {
  for (const Value& value : values_)
    if (value.spec->name == name) {
      assert(value.spec->type == type && "parameter read as another type than declared");
      (void)type;
      return value;
    }
  assert(false && "parameter not declared");
  static const Value kNone;
  return kNone;
}

long ParameterValues::Integer(std::string_view name) const {
  const Value& value = Find(name, ParameterType::kInteger);
  return value.integers.empty() ? 0 : value.integers[0];
}

const std::vector<long>& ParameterValues::Integers(std::string_view name) const {
  return Find(name, ParameterType::kInteger).integers;
}

double ParameterValues::Number(std::string_view name) const {
  const Value& value = Find(name, ParameterType::kNumber);
  return value.numbers.empty() ? 0 : value.numbers[0];
}

const std::vector<double>& ParameterValues::Numbers(std::string_view name) const {
  return Find(name, ParameterType::kNumber).numbers;
}

const std::string& ParameterValues::Choice(std::string_view name) const {
  return Find(name, ParameterType::kChoice).choice;
}

bool ParameterValues::Flag(std::string_view name) const {
  return Find(name, ParameterType::kFlag).flag;
}

bool ParameterValues::Given(std::string_view name) const {
  for (const Value& value : values_)
    if (value.spec->name == name) return value.given;
  assert(false && "parameter not declared");
  return false;
}

}  // namespace asbuilt
