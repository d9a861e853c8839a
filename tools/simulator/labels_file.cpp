#include "tools/simulator/labels_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace asbuilt::sim {
namespace {

std::uint32_t ReadU32(const unsigned char* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

void AppendU32(std::string& out, std::uint32_t value) {
  const char bytes[4] = {static_cast<char>(value & 0xff), static_cast<char>((value >> 8) & 0xff),
                         static_cast<char>((value >> 16) & 0xff),
                         static_cast<char>((value >> 24) & 0xff)};
  out.append(bytes, 4);
}

void AppendLabels(std::string& out, const std::int32_t* labels, std::size_t count) {
  const std::size_t start = out.size();
  out.resize(start + 4 * count);
  char* p = out.data() + start;
  for (std::size_t i = 0; i < count; ++i) {
    const auto v = static_cast<std::uint32_t>(labels[i]);
    p[0] = static_cast<char>(v & 0xff);
    p[1] = static_cast<char>((v >> 8) & 0xff);
    p[2] = static_cast<char>((v >> 16) & 0xff);
    p[3] = static_cast<char>((v >> 24) & 0xff);
    p += 4;
  }
}

std::string LabelsFileHeader(std::uint32_t station_count) {
  std::string out(kLabelsMagic, sizeof kLabelsMagic);
  AppendU32(out, kLabelsVersion);
  AppendU32(out, station_count);
  return out;
}

std::string LabelsStationHeader(std::uint32_t columns, std::uint32_t rows) {
  std::string out;
  AppendU32(out, columns);
  AppendU32(out, rows);
  return out;
}

Result<std::vector<LabelsScan>> ReadLabelsFile(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) return Status::NotFound(path + ": cannot open: " + std::strerror(errno));
  unsigned char header[16];
  if (std::fread(header, 1, sizeof header, file.get()) != sizeof header)
    return Status::BadInput(path + ": truncated header");
  if (std::memcmp(header, kLabelsMagic, sizeof kLabelsMagic) != 0)
    return Status::BadInput(path + ": not a labels file (bad magic)");
  if (ReadU32(header + 8) != kLabelsVersion)
    return Status::Unsupported(path + ": labels format version " +
                               std::to_string(ReadU32(header + 8)));
  const std::uint32_t stations = ReadU32(header + 12);
  std::vector<LabelsScan> scans;
  for (std::uint32_t s = 0; s < stations; ++s) {
    unsigned char dims[8];
    if (std::fread(dims, 1, sizeof dims, file.get()) != sizeof dims)
      return Status::Corruption(path + ": station " + std::to_string(s) + ": truncated header");
    LabelsScan scan;
    scan.columns = ReadU32(dims);
    scan.rows = ReadU32(dims + 4);
    const std::uint64_t cells = std::uint64_t{scan.columns} * scan.rows;
    if (cells > (std::uint64_t{1} << 32))
      return Status::Corruption(path + ": station " + std::to_string(s) + ": implausible grid");
    std::vector<unsigned char> bytes(static_cast<std::size_t>(cells) * 4);
    if (std::fread(bytes.data(), 1, bytes.size(), file.get()) != bytes.size())
      return Status::Corruption(path + ": station " + std::to_string(s) + ": truncated labels");
    scan.labels.resize(static_cast<std::size_t>(cells));
    for (std::size_t i = 0; i < scan.labels.size(); ++i)
      scan.labels[i] = static_cast<std::int32_t>(ReadU32(bytes.data() + 4 * i));
    scans.push_back(std::move(scan));
  }
  if (std::fgetc(file.get()) != EOF) return Status::Corruption(path + ": trailing bytes");
  return scans;
}

}  // namespace asbuilt::sim
