#include "engine/mesh/region_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace asbuilt {
namespace {

constexpr char kMagic[8] = {'A', 'S', 'B', 'R', 'E', 'G', '0', '1'};
constexpr std::size_t kHeader = 8 + 4 + 8, kRecord = 8;

template <typename T>
void Put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <typename T>
T Get(const std::string& in, std::size_t at) {
  T value;
  std::memcpy(&value, in.data() + at, sizeof(T));
  return value;
}

}  // namespace

Status WriteRegionFile(const std::string& path, const RegionFile& region) {
  std::string bytes(kMagic, sizeof(kMagic));
  Put<std::uint32_t>(bytes, region.scan);
  Put<std::uint64_t>(bytes, region.vertices.size());
  for (const VertexHandle& v : region.vertices) {
    Put<std::uint16_t>(bytes, v.tile.row);
    Put<std::uint16_t>(bytes, v.tile.col);
    Put<std::uint32_t>(bytes, v.id);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return Status::IoError(path + ": cannot write: " + std::strerror(errno));
  return Status::Ok();
}

Result<RegionFile> ReadRegionFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  if (size < kHeader)
    return Status::BadInput(path + ": byte 0: " + std::to_string(size) +
                            " bytes, too short for a region file");
  std::string header(kHeader, '\0');
  in.read(header.data(), kHeader);
  if (std::memcmp(header.data(), kMagic, sizeof(kMagic)) != 0)
    return Status::BadInput(path + ": byte 0: not a region file (no ASBREG01 magic)");
  RegionFile region;
  region.scan = Get<std::uint32_t>(header, 8);
  const auto count = Get<std::uint64_t>(header, 12);
  if (count > (size - kHeader) / kRecord || kHeader + count * kRecord != size)
    return Status::BadInput(path + ": byte 12: declares " + std::to_string(count) +
                            " vertices but holds " + std::to_string(size - kHeader) +
                            " bytes of them");
  std::string body(static_cast<std::size_t>(count * kRecord), '\0');
  in.read(body.data(), static_cast<std::streamsize>(body.size()));
  if (!in) return Status::BadInput(path + ": byte " + std::to_string(kHeader) + ": truncated");
  region.vertices.resize(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < region.vertices.size(); ++i) {
    region.vertices[i].tile.row = Get<std::uint16_t>(body, i * kRecord);
    region.vertices[i].tile.col = Get<std::uint16_t>(body, i * kRecord + 2);
    region.vertices[i].id = Get<std::uint32_t>(body, i * kRecord + 4);
  }
  return region;
}

}  // namespace asbuilt
