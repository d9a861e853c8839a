// E57 compressed vector sections (ASTM E2807 §9.9–9.11): the binary records of a scan's points,
// streamed packet by packet.
//
// Owns: the section header (id 1, logical length, first data packet), the packet sequence (data
// packets with one buffer per bytestream, index and empty packets skipped), and the default
// bit-pack codec: each prototype field is one bytestream, the concatenation of its buffers over
// all data packets; Integer and ScaledInteger values are stored as (raw − minimum) in
// bit_width(maximum − minimum) bits, least significant bit first, records back to back across
// byte and packet boundaries; Float and Double as 4- and 8-byte little-endian IEEE values.
// Each selected bytestream has its own cursor through the packets, so a writer that lays the
// streams out unevenly costs nothing but re-reads: memory is a 16 MiB cache of parsed packets
// (the cursors of one run read the same packets one after another) plus one packet per cursor,
// whatever the layout.
// Streams that are not selected (normals, time stamps, ...) are never read.
// Errors are kBadInput naming the file and the byte (or page, from the physical layer): a packet
// that runs past its section or does not add up, a bytestream count that differs from the
// prototype's, and a record count that exceeds the data ("declares N records, but bytestream X
// ends after record M").
// Thread-safety: a reader is used by one thread at a time; DecodeField is reentrant.
#pragma once

#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/ingest/formats/e57_pages.hpp"
#include "engine/ingest/formats/e57_xml.hpp"

namespace asbuilt {

// Where the bits of a run of consecutive records of one bytestream start. The bytes must be
// followed by 8 readable bytes (padding) for wide loads.
struct E57BitView {
  const std::uint8_t* bytes = nullptr;
  unsigned first_bit = 0;  // where the first record starts in bytes[0]
};

// The bits of one bytestream for a run of consecutive records.
struct E57BitRun {
  std::vector<std::uint8_t> bytes;  // followed by 8 zero bytes of padding
  unsigned first_bit = 0;
  E57BitView view() const { return {bytes.data(), first_bit}; }
};

class E57VectorReader {
 public:
  // The section at physical offset `section` of `file`, `record_count` records of `prototype`;
  // `streams` are the prototype indices to read (none of them a String). `what` names the vector
  // in messages ("data3D/0 points"). The file must outlive the reader.
  static Result<std::unique_ptr<E57VectorReader>> Open(
      const E57PagedFile& file, std::uint64_t section, std::uint64_t record_count,
      const std::vector<E57Field>& prototype, std::vector<std::size_t> streams, std::string what);
  ~E57VectorReader();

  // The next `records` records (REQUIRES: records <= records_left()) of every selected stream,
  // `runs[k]` for `streams[k]` (empty for a constant integer field).
  Status Read(std::uint64_t records, std::vector<E57BitRun>& runs);
  // Back to the first record.
  void Rewind();

  std::uint64_t records_left() const { return record_count_ - next_record_; }
  std::uint64_t next_record() const { return next_record_; }
  // Physical offsets of the section and of the furthest packet read so far (for progress).
  std::uint64_t section_begin() const { return E57PagedFile::ToPhysical(section_begin_); }
  std::uint64_t section_end() const { return E57PagedFile::ToPhysical(section_end_); }
  std::uint64_t position() const;

 private:
  struct Packet;
  struct Cursor;
  E57VectorReader() = default;
  Result<std::shared_ptr<const Packet>> LoadPacket(std::uint64_t logical);
  Status Take(Cursor& cursor, std::uint64_t bits, E57BitRun& run);
  Status Advance(Cursor& cursor);

  const E57PagedFile* file_ = nullptr;
  std::string what_;
  std::vector<E57Field> fields_;  // the selected fields
  std::size_t prototype_streams_ = 0;
  std::vector<std::size_t> streams_;
  std::uint64_t record_count_ = 0, next_record_ = 0;
  std::uint64_t section_begin_ = 0, section_end_ = 0, first_packet_ = 0;  // logical
  std::vector<std::unique_ptr<Cursor>> cursors_;
  // Parsed packets, most recently used first, up to kCacheBytes (and at least one per cursor):
  // the cursors of one chunk read the same packets one after another.
  std::list<std::shared_ptr<const Packet>> cache_;
  std::unordered_map<std::uint64_t, std::list<std::shared_ptr<const Packet>>::iterator> cached_;
  std::uint64_t cache_bytes_ = 0;
};

// Values first .. first + count − 1 of `field` from `run` into `out`: integers as their value,
// scaled integers as raw · scale + offset, floats widened to double.
// REQUIRES: run holds at least first + count records of field.
void DecodeField(const E57Field& field, E57BitView run, std::size_t first, std::size_t count,
                 double* out);
// The same for an Integer or ScaledInteger field, as raw integers (indices, invalid states).
void DecodeRawIntegers(const E57Field& field, E57BitView run, std::size_t first, std::size_t count,
                       std::int64_t* out);

}  // namespace asbuilt
