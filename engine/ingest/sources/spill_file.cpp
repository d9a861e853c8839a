#include "engine/ingest/sources/spill_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace asbuilt {

SpillFile::~SpillFile() {
  if (file_) std::fclose(file_);
}

Status SpillFile::Open(const std::string& path, std::size_t buffer_bytes,
                       std::size_t attribute_bytes) {
  path_ = path;
  record_bytes_ = kSpillRecord + attribute_bytes;
  file_ = std::fopen(path.c_str(), "w+b");
  if (!file_) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
  buffer_.resize(buffer_bytes);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  return Status::Ok();
}

Status SpillFile::Append(const std::uint8_t* record) {
  if (std::fwrite(record, record_bytes_, 1, file_) != 1)
    return Status::IoError(path_ + ": write: " + std::strerror(errno));
  return Status::Ok();
}

Status SpillFile::AppendRecords(const std::uint8_t* records, std::size_t count) {
  if (count > 0 && std::fwrite(records, record_bytes_, count, file_) != count)
    return Status::IoError(path_ + ": write: " + std::strerror(errno));
  return Status::Ok();
}

void SpillFile::Encode(std::uint8_t* record, std::uint32_t column, std::uint32_t row,
                       const std::int64_t q[3], std::uint16_t intensity, const std::uint8_t rgb[3],
                       const std::uint8_t* attributes, std::size_t attribute_bytes) {
  std::memcpy(record, &column, 4);
  std::memcpy(record + 4, &row, 4);
  std::memcpy(record + 8, q, 24);
  std::memcpy(record + 32, &intensity, 2);
  std::memcpy(record + 34, rgb, 3);
  if (attribute_bytes) std::memcpy(record + kSpillRecord, attributes, attribute_bytes);
}

Status SpillFile::Append(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
                         std::uint16_t intensity, const std::uint8_t rgb[3],
                         const std::uint8_t* attributes) {
  std::vector<std::uint8_t>& record = scratch_;
  record.resize(record_bytes_);
  Encode(record.data(), column, row, q, intensity, rgb, attributes, record_bytes_ - kSpillRecord);
  return Append(record.data());
}

void SpillFile::Decode(const std::uint8_t* record, std::uint32_t& column, std::uint32_t& row,
                       std::int64_t q[3], std::uint16_t& intensity) {
  std::memcpy(&column, record, 4);
  std::memcpy(&row, record + 4, 4);
  std::memcpy(q, record + 8, 24);
  std::memcpy(&intensity, record + 32, 2);
}

Status SpillFile::ForEach(const std::function<void(const std::uint8_t*)>& each) {
  if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
    return Status::IoError(path_ + ": " + std::strerror(errno));
  std::vector<std::uint8_t> block(record_bytes_ * 65536);
  while (true) {
    const std::size_t got = std::fread(block.data(), record_bytes_, 65536, file_);
    for (std::size_t i = 0; i < got; ++i)
      each(block.data() + i * record_bytes_);
    if (got < 65536) break;
  }
  if (std::ferror(file_)) return Status::IoError(path_ + ": read: " + std::strerror(errno));
  return Status::Ok();
}

Status SpillFile::ForEachBlock(
    std::size_t block_records,
    const std::function<Status(const std::uint8_t*, std::size_t)>& each) {
  if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
    return Status::IoError(path_ + ": " + std::strerror(errno));
  std::vector<std::uint8_t> block(record_bytes_ * block_records);
  while (true) {
    const std::size_t got = std::fread(block.data(), record_bytes_, block_records, file_);
    if (got > 0) ASBUILT_RETURN_IF_ERROR(each(block.data(), got));
    if (got < block_records) break;
  }
  if (std::ferror(file_)) return Status::IoError(path_ + ": read: " + std::strerror(errno));
  return Status::Ok();
}

SpillDir::SpillDir(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

SpillDir::~SpillDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

Status SpillDir::Create() {
  std::error_code ec;
  std::filesystem::create_directories(path_, ec);
  if (ec) return Status::IoError(path_ + ": " + ec.message());
  return Status::Ok();
}

}  // namespace asbuilt
