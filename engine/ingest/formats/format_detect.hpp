// DetectFormat: which reader handles a scan file, from its first bytes (never from its name).
//
// Owns: the recognition rules, in order: "ASTM-E57" → E57; "LASF" → LAS (a LAZ file too: its
// reader refuses it); "ply" as the first line → PLY; a "# .PCD" comment or a VERSION / FIELDS
// line first → PCD; two integer lines → PTX; one integer line (a point count) then a line of at
// least three numbers → Leica PTS; a line of at least three numbers (after an optional line of
// column names) → XYZ text; and ReadHead, the first bytes of a file.
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

enum class InputFormat { kPtx, kPly, kPcd, kXyz, kE57, kLas, kPts };

// The format of the file whose first bytes are `head` (up to a few KB; `path` names it in
// messages). kBadInput for an empty file, kUnsupported naming what it saw otherwise.
Result<InputFormat> DetectFormat(std::string_view head, const std::string& path);

// The first 4096 bytes of the file at `path` (fewer when it is shorter); `name` names it in
// messages. kNotFound, kBadInput for a directory, kIoError.
Result<std::string> ReadHead(const std::string& path, const std::string& name);

}  // namespace asbuilt
