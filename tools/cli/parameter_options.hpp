// The CLI options of declared parameters (engine/jobs/parameters.hpp): one option per parameter,
// named after it (`max_incidence` → --max-incidence), with its help, default and accepted range
// or choices shown, and checked while parsing by the declaration's own check — so a visitor's or
// a job's options are generated, never written out by hand.
// Owns: the options' storage and the text values given on the command line.
// Thread-safety: main thread only, while parsing.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/jobs/parameters.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace asbuilt::cli {

class ParameterOptions {
 public:
  // Adds the options of `specs` to `command`. A bad value fails the parse with CLI11's usage
  // error "--NAME: 'TEXT' is not DESCRIPTION" (exit 1). `specs` must outlive the object.
  static std::shared_ptr<ParameterOptions> Add(CLI::App& command,
                                               std::span<const ParameterSpec> specs);

  // The values given on the command line, by parameter name; the others take their declared
  // defaults when the texts are validated (ParseParameters).
  ParameterTexts Texts() const;

 private:
  explicit ParameterOptions(std::span<const ParameterSpec> specs);

  std::span<const ParameterSpec> specs_;
  std::vector<std::string> texts_;
  std::unique_ptr<bool[]> flags_;
  std::vector<CLI::Option*> options_;
};

// "--" and the name with '_' as '-': the option of parameter `name`.
std::string OptionName(std::string_view name);

}  // namespace asbuilt::cli
