// Numbers in scan text: splitting a line into fields and parsing them with fast_float (never with
// streams: locale-free and several times faster).
//
// Owns: the field splitter shared by the text readers (whitespace runs, or one delimiter such as
// ',' or ';' with blanks around fields ignored) and the number parser (a leading '+' accepted, as
// C's strtod does; "nan"/"inf" parse, callers decide whether they are allowed).
// Thread-safety: pure functions.
#pragma once

#include <string_view>
#include <vector>

namespace asbuilt {

// `delimiter` 0 splits at runs of spaces and tabs; otherwise at each `delimiter` (so "1,,2" has an
// empty middle field). A trailing '\r' is ignored.
void SplitFields(std::string_view line, char delimiter, std::vector<std::string_view>& fields);

// True when all of `token` is one number.
bool ParseNumber(std::string_view token, double& value);

// True when the line holds only blanks, or is a comment ('#' or "//" first).
bool IsBlankOrComment(std::string_view line);

}  // namespace asbuilt
