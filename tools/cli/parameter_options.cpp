#include "tools/cli/parameter_options.hpp"

#include <CLI/CLI.hpp>

namespace asbuilt::cli {
namespace {

std::string TypeName(const ParameterSpec& spec) {
  std::string one;
  switch (spec.type) {
    case ParameterType::kInteger:
      one = "INT";
      break;
    case ParameterType::kNumber:
      one = "NUMBER";
      break;
    case ParameterType::kChoice:
      return "NAME";
    case ParameterType::kFlag:
      return "";
  }
  std::string name = one;
  for (std::uint32_t i = 1; i < spec.count; ++i)
    name += "," + one;
  return name;
}

// The declaration's own check, run by CLI11 on the option's text.
CLI::Validator CheckOf(const ParameterSpec& spec) {
  return CLI::Validator(
      [&spec](std::string& text) {
        const Status checked = CheckParameterText(spec, text);
        return checked.ok() ? std::string() : checked.message();
      },
      DescribeAccepted(spec), std::string(spec.name));
}

}  // namespace

std::string OptionName(std::string_view name) {
  std::string option = "--" + std::string(name);
  for (char& c : option)
    if (c == '_') c = '-';
  return option;
}

ParameterOptions::ParameterOptions(std::span<const ParameterSpec> specs)
    : specs_(specs), texts_(specs.size()), flags_(new bool[specs.size()]()) {}

std::shared_ptr<ParameterOptions> ParameterOptions::Add(CLI::App& command,
                                                        std::span<const ParameterSpec> specs) {
  std::shared_ptr<ParameterOptions> added(new ParameterOptions(specs));
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const ParameterSpec& spec = specs[i];
    const std::string help(spec.help);
    if (spec.type == ParameterType::kFlag) {
      added->options_.push_back(command.add_flag(OptionName(spec.name), added->flags_[i], help));
      continue;
    }
    CLI::Option* option = command.add_option(OptionName(spec.name), added->texts_[i], help);
    option->type_name(TypeName(spec))->check(CheckOf(spec));
    if (!spec.default_text.empty()) option->default_str(std::string(spec.default_text));
    added->options_.push_back(option);
  }
  return added;
}

ParameterTexts ParameterOptions::Texts() const {
  ParameterTexts texts;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    if (options_[i]->count() == 0) continue;
    const bool flag = specs_[i].type == ParameterType::kFlag;
    texts.Set(std::string(specs_[i].name), flag ? (flags_[i] ? "true" : "false") : texts_[i]);
  }
  return texts;
}

}  // namespace asbuilt::cli
