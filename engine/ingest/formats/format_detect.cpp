#include "engine/ingest/formats/format_detect.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <vector>

#include "engine/ingest/formats/pts_format.hpp"
#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

bool IsNumericLine(std::string_view line, std::vector<std::string_view>& fields) {
  const char delimiter = line.find(',') != std::string_view::npos   ? ','
                         : line.find(';') != std::string_view::npos ? ';'
                                                                    : '\0';
  SplitFields(line, delimiter, fields);
  if (fields.size() < 3) return false;
  double value;
  return std::all_of(fields.begin(), fields.end(),
                     [&](std::string_view f) { return ParseNumber(f, value); });
}

}  // namespace

Result<InputFormat> DetectFormat(std::string_view head, const std::string& path) {
  if (head.starts_with("ASTM-E57")) return InputFormat::kE57;
  if (head.starts_with("LASF")) return InputFormat::kLas;
  if (head.starts_with("ply\n") || head.starts_with("ply\r\n")) return InputFormat::kPly;
  // Whole lines of the head (the last one only when the head is the whole file).
  std::vector<std::string_view> lines;
  for (std::size_t pos = 0; pos < head.size();) {
    const std::size_t end = head.find('\n', pos);
    if (end == std::string_view::npos) {
      if (head.size() < 4096) lines.push_back(head.substr(pos));
      break;
    }
    lines.push_back(head.substr(pos, end - pos));
    pos = end + 1;
  }
  for (std::string_view line : lines) {
    if (line.starts_with("# .PCD")) return InputFormat::kPcd;
    if (line.starts_with("#")) continue;
    if (line.starts_with("VERSION") || line.starts_with("FIELDS")) return InputFormat::kPcd;
    break;
  }
  // PTX starts with two integer lines (columns, rows).
  std::size_t pos = 0;
  int integer_lines = 0;
  while (integer_lines < 2 && pos < head.size()) {
    const std::size_t end = head.find('\n', pos);
    std::string_view line =
        head.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
      line.remove_suffix(1);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front())))
      line.remove_prefix(1);
    if (line.empty() || !std::all_of(line.begin(), line.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c));
        }))
      break;
    ++integer_lines;
    if (end == std::string_view::npos) break;
    pos = end + 1;
  }
  if (integer_lines == 2) return InputFormat::kPtx;
  // PTS: a count line, then (past empty blocks' count lines) a line of numbers.
  {
    std::vector<std::string_view> fields;
    bool counted = false;
    for (std::string_view line : lines) {
      if (IsBlankOrComment(line)) continue;
      if (IsPtsCountLine(line)) {
        counted = true;
        continue;
      }
      if (counted && IsNumericLine(line, fields)) return InputFormat::kPts;
      break;
    }
  }
  // XYZ: the first data line has three or more numbers, after at most one line of names.
  {
    std::vector<std::string_view> fields;
    int seen = 0;
    for (std::string_view line : lines) {
      if (IsBlankOrComment(line)) continue;
      if (IsNumericLine(line, fields)) return InputFormat::kXyz;
      if (++seen == 2) break;
    }
  }
  if (std::all_of(head.begin(), head.end(),
                  [](char c) { return std::isspace(static_cast<unsigned char>(c)); }))
    return Status::BadInput(path + ": is empty");
  return Status::Unsupported(path + ": not a recognised scan format (begins with " +
                             ShownText(head, 16) +
                             "); this build reads PTX, PLY, PCD, XYZ/TXT/CSV, PTS, E57 and LAS");
}

Result<std::string> ReadHead(const std::string& path, const std::string& name) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return Status::NotFound(name + ": no such file");
    return Status::IoError(name + ": cannot open: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    return Status::BadInput(name + ": is a directory");
  }
  std::string head(4096, '\0');
  ssize_t got;
  do {
    got = ::pread(fd, head.data(), head.size(), 0);
  } while (got < 0 && errno == EINTR);
  const int error = errno;
  ::close(fd);
  if (got < 0) return Status::IoError(name + ": read: " + std::strerror(error));
  head.resize(static_cast<std::size_t>(got));
  return head;
}

}  // namespace asbuilt
