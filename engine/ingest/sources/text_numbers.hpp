// Numbers in scan text: cutting a chunk into lines, splitting a line into fields and parsing them
// with fast_float (never with streams: locale-free and several times faster).
//
// Owns: the line walk shared by the text readers (each line numbered, for their errors), the
// text shown in an error (ShownText), the field splitter (whitespace runs, or one delimiter such as
// ',' or ';' with blanks around fields ignored) and the number parser (a leading '+' accepted, as
// C's strtod does; "nan"/"inf" parse, callers decide whether they are allowed). Thread-safety: pure
// functions.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

// Calls `each(line, number)` for every line of `text` (lines end at '\n', the last one perhaps not;
// a '\r' before the '\n' stays in the line), numbered from `first_line`; stops at the first
// failure and returns it.
template <typename Each>
Status ForEachLine(std::string_view text, std::uint64_t first_line, Each&& each) {
  std::uint64_t number = first_line;
  for (std::size_t pos = 0; pos < text.size(); ++number) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ASBUILT_RETURN_IF_ERROR(each(text.substr(pos, end - pos), number));
    pos = end + 1;
  }
  return Status::Ok();
}

// `delimiter` 0 splits at runs of spaces and tabs; otherwise at each `delimiter` (so "1,,2" has an
// empty middle field). A trailing '\r' is ignored.
void SplitFields(std::string_view line, char delimiter, std::vector<std::string_view>& fields);

// True when all of `token` is one number.
bool ParseNumber(std::string_view token, double& value);

// True when the line holds only blanks, or is a comment ('#' or "//" first).
bool IsBlankOrComment(std::string_view line);

// fields[wanted[k]] into values[k] for each k < count whose wanted[k] >= 0 (the others keep
// theirs). False, with what is wrong in `problem`, when one is not a number or not finite.
bool ParseFiniteFields(const std::vector<std::string_view>& fields, const int* wanted, int count,
                       double* values, std::string& problem);

// `text` as a text reader's error shows it: in single quotes, printable ASCII as is, every other
// byte as \xNN, cut after `max_bytes` input bytes with "..."
// — so a line of binary garbage never puts raw bytes on the user's terminal.
std::string ShownText(std::string_view text, std::size_t max_bytes = 40);

// kBadInput "name: line N: problem", the error of a text reader.
Status LineError(const std::string& name, std::uint64_t line, const std::string& problem);

}  // namespace asbuilt
