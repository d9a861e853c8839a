// Declared parameters: what a visitor or a job accepts, declared once and used everywhere.
//
// Owns: the declaration of a parameter (name, type, default, range or choices, help), the text
// values a caller gives (the CLI's options, the query API's key = value pairs), and their
// validation into typed values. The CLI builds its options from the declarations
// (tools/cli/parameter_options.hpp), the query API lists them (`visitors`, `jobs`), and a
// factory or job reads only validated ParameterValues, so a default, a range or a choice exists
// in one place.
// Types: an integer or a number (`count` of them, comma-separated, when count > 1), a choice of
// names, a flag (true/false, also 1/0). A parameter with an empty default is optional: absent
// unless given (ParameterValues::Given).
// Thread-safety: declarations are immutable tables; the rest are values and pure functions.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

enum class ParameterType : std::uint8_t { kInteger, kNumber, kChoice, kFlag };

// "integer", "number", "choice", "flag".
std::string_view ParameterTypeName(ParameterType type);

struct ParameterSpec {
  std::string_view name = {};  // "max_incidence": the API's key; the CLI's is --max-incidence
  ParameterType type = ParameterType::kNumber;
  std::string_view default_text = {};  // as a caller writes it ("7", "tukey", "false"); "" = none
  std::string_view help = {};
  double min = 0, max = 0;        // inclusive, of an integer or number (each one when count > 1)
  std::string_view choices = {};  // of a choice: the names, '|'-separated ("tukey|lorentz|ls")
  std::uint32_t count = 1;        // values of an integer or number parameter
};

// The names of a choice, in declaration order.
std::vector<std::string_view> ChoiceNames(const ParameterSpec& spec);

// What a value of `spec` must be, for help and errors: "an integer in [3, 65]", "one of tukey,
// lorentz, ls", "2 numbers in [-360, 360], separated by commas", "true or false".
std::string DescribeAccepted(const ParameterSpec& spec);

// kInvalidArgument "'TEXT' is not DESCRIPTION" (without the parameter's name) when `text` is not
// a value of `spec`.
Status CheckParameterText(const ParameterSpec& spec, std::string_view text);

// Parameters by name as text, as a caller gives them ("window" → "7").
class ParameterTexts {
 public:
  ParameterTexts() = default;
  ParameterTexts(std::initializer_list<std::pair<const std::string, std::string>> values)
      : values_(values) {}
  void Set(std::string key, std::string value) { values_[std::move(key)] = std::move(value); }
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  std::map<std::string, std::string> values_;
};

// Validated, typed values of a declaration: every declared parameter, given or defaulted.
// Reading a name the declaration lacks, or as another type, is a programmer error (asserted).
class ParameterValues {
 public:
  long Integer(std::string_view name) const;
  const std::vector<long>& Integers(std::string_view name) const;
  double Number(std::string_view name) const;
  const std::vector<double>& Numbers(std::string_view name) const;
  const std::string& Choice(std::string_view name) const;
  bool Flag(std::string_view name) const;
  // Whether the caller gave it (else it holds its default, or nothing for an optional one).
  bool Given(std::string_view name) const;

 private:
  friend Result<ParameterValues> ParseParameters(std::span<const ParameterSpec> specs,
                                                 const ParameterTexts& texts);
  struct Value {
    const ParameterSpec* spec = nullptr;
    bool given = false;
    std::vector<long> integers;
    std::vector<double> numbers;
    std::string choice;
    bool flag = false;
  };
  const Value& Find(std::string_view name, ParameterType type) const;

  std::vector<Value> values_;
};

// Checks `texts` against `specs`: kInvalidArgument naming an unknown key (and the known ones), or
// "parameter NAME: 'TEXT' is not DESCRIPTION" for a bad value; defaults fill the rest.
Result<ParameterValues> ParseParameters(std::span<const ParameterSpec> specs,
                                        const ParameterTexts& texts);

}  // namespace asbuilt
