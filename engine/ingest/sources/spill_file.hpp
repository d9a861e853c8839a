// Spill files of the bounded-memory ingest paths: points that cannot stay in memory until their
// band is emitted are appended to one file per group of bands and read back group by group.
//
// Owns: SpillDir (a directory under the archive, emptied when created and removed with its
// content when destroyed, so a killed run's leftovers never matter) and SpillFile (fixed-size
// records, buffered appends, one sequential read back). A record is 37 bytes — column, row (u32),
// quantised x y z (3 × i64), 16-bit intensity, r g b — followed by the point's attribute record
// of A bytes when the scan has attributes (formats/point_attributes.hpp), so 37 + A in all.
// Thread-safety: one thread at a time per object.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

inline constexpr std::size_t kSpillRecord = 37;  // without attributes

class SpillFile {
 public:
  SpillFile() = default;
  ~SpillFile();
  SpillFile(const SpillFile&) = delete;
  SpillFile& operator=(const SpillFile&) = delete;

  // Records of kSpillRecord + `attribute_bytes` bytes.
  Status Open(const std::string& path, std::size_t buffer_bytes, std::size_t attribute_bytes = 0);
  std::size_t record_bytes() const { return record_bytes_; }
  Status Append(const std::uint8_t* record);
  // Appends the record of one point (`attributes`: attribute_bytes of them).
  Status Append(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
                std::uint16_t intensity, const std::uint8_t rgb[3],
                const std::uint8_t* attributes = nullptr);
  // Appends `count` records laid out back to back.
  Status AppendRecords(const std::uint8_t* records, std::size_t count);
  // Calls `each` with every record, in the order written.
  Status ForEach(const std::function<void(const std::uint8_t*)>& each);
  // Calls `each` with the records in blocks of at most `block_records` (back to back), in order.
  Status ForEachBlock(std::size_t block_records,
                      const std::function<Status(const std::uint8_t*, std::size_t)>& each);
  // Writes the record of one point to `record` (kSpillRecord + attribute_bytes bytes).
  static void Encode(std::uint8_t* record, std::uint32_t column, std::uint32_t row,
                     const std::int64_t q[3], std::uint16_t intensity, const std::uint8_t rgb[3],
                     const std::uint8_t* attributes = nullptr, std::size_t attribute_bytes = 0);
  // Decodes a record written by Append; its colour is at Colour(record).
  static void Decode(const std::uint8_t* record, std::uint32_t& column, std::uint32_t& row,
                     std::int64_t q[3], std::uint16_t& intensity);
  static const std::uint8_t* Colour(const std::uint8_t* record) { return record + 34; }
  static const std::uint8_t* Attributes(const std::uint8_t* record) {
    return record + kSpillRecord;
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::size_t record_bytes_ = kSpillRecord;
  std::vector<std::uint8_t> scratch_;  // Append's one record
  std::vector<char> buffer_;
};

class SpillDir {
 public:
  explicit SpillDir(std::string path);
  ~SpillDir();
  SpillDir(const SpillDir&) = delete;
  SpillDir& operator=(const SpillDir&) = delete;
  Status Create();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace asbuilt
