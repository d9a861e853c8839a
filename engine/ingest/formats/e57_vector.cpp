#include "engine/ingest/formats/e57_vector.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace asbuilt {
namespace {

// E57 binary data is little-endian; the loads below assume a little-endian host.
static_assert(std::endian::native == std::endian::little);

constexpr std::uint8_t kIndexPacket = 0, kDataPacket = 1, kEmptyPacket = 2;
constexpr std::size_t kPadding = 8;
constexpr std::size_t kCacheBytes = 16u << 20;

std::uint64_t Le64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

std::uint16_t Le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}

// Bit `bit` onwards of `p` (at least `bits` <= 64 valid bits; padding makes the loads safe).
inline std::uint64_t Bits(const std::uint8_t* p, std::uint64_t bit, unsigned bits) {
  const std::uint8_t* at = p + (bit >> 3);
  const unsigned shift = static_cast<unsigned>(bit & 7);
  std::uint64_t v = Le64(at) >> shift;
  if (shift + bits > 64) v |= std::uint64_t{at[8]} << (64 - shift);
  return bits == 64 ? v : v & ((std::uint64_t{1} << bits) - 1);
}

}  // namespace

struct E57VectorReader::Packet {
  std::uint64_t offset = 0, next = 0;  // logical offsets of this packet and the one after
  bool data = false;
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint32_t> start, size;  // per bytestream, within bytes
};

struct E57VectorReader::Cursor {
  std::size_t stream = 0;  // bytestream number in the packets
  std::uint64_t next = 0;  // logical offset of the next packet to look at
  std::shared_ptr<const Packet> packet;
  std::size_t pos = 0, end = 0;  // unread bytes of this stream in `packet`
  unsigned bit = 0;              // bits of bytes[pos] already consumed
  std::uint64_t consumed_bits = 0;
};

E57VectorReader::~E57VectorReader() = default;

Result<std::unique_ptr<E57VectorReader>> E57VectorReader::Open(
    const E57PagedFile& file, std::uint64_t section, std::uint64_t record_count,
    const std::vector<E57Field>& prototype, std::vector<std::size_t> streams, std::string what) {
  std::unique_ptr<E57VectorReader> reader(new E57VectorReader());
  reader->file_ = &file;
  reader->what_ = std::move(what);
  reader->record_count_ = record_count;
  reader->prototype_streams_ = prototype.size();
  reader->streams_ = std::move(streams);
  const std::string& name = file.name();
  const std::string where = name + ": byte " + std::to_string(section) + ": " + reader->what_;
  for (std::size_t s : reader->streams_) {
    if (s >= prototype.size() || prototype[s].type == E57FieldType::kString)
      return Status::Internal(where + ": stream " + std::to_string(s) + " cannot be decoded");
    reader->fields_.push_back(prototype[s]);
  }
  if (!E57PagedFile::IsPayload(section) ||
      E57PagedFile::ToLogical(section) + 32 > file.logical_size())
    return Status::BadInput(where + ": the compressed vector section lies outside the file");
  std::uint8_t header[32];
  ASBUILT_RETURN_IF_ERROR(
      file.Read(E57PagedFile::ToLogical(section), header, "a compressed vector section header"));
  if (header[0] != 1)
    return Status::BadInput(where + ": section id " + std::to_string(header[0]) +
                            " where a compressed vector section (id 1) should start");
  const std::uint64_t length = Le64(header + 8), data = Le64(header + 16);
  reader->section_begin_ = E57PagedFile::ToLogical(section);
  if (length < 32 || length > file.logical_size() - reader->section_begin_)
    return Status::BadInput(where + ": section length " + std::to_string(length) +
                            " does not fit the file");
  reader->section_end_ = reader->section_begin_ + length;
  if (record_count > 0) {
    if (!E57PagedFile::IsPayload(data) ||
        E57PagedFile::ToLogical(data) < reader->section_begin_ + 32 ||
        E57PagedFile::ToLogical(data) >= reader->section_end_)
      return Status::BadInput(where + ": first data packet offset " + std::to_string(data) +
                              " lies outside the section");
    reader->first_packet_ = E57PagedFile::ToLogical(data);
  }
  for (std::size_t k = 0; k < reader->streams_.size(); ++k) {
    auto cursor = std::make_unique<Cursor>();
    cursor->stream = reader->streams_[k];
    reader->cursors_.push_back(std::move(cursor));
  }
  reader->Rewind();
  return reader;
}

void E57VectorReader::Rewind() {
  next_record_ = 0;
  for (auto& cursor : cursors_) {
    const std::size_t stream = cursor->stream;
    *cursor = Cursor{};
    cursor->stream = stream;
    cursor->next = first_packet_;
  }
  cache_.clear();
  cached_.clear();
  cache_bytes_ = 0;
}

std::uint64_t E57VectorReader::position() const {
  std::uint64_t furthest = section_begin_;
  for (const auto& cursor : cursors_)
    furthest = std::max(furthest, cursor->next);
  return E57PagedFile::ToPhysical(std::min(furthest, section_end_));
}

Result<std::shared_ptr<const E57VectorReader::Packet>> E57VectorReader::LoadPacket(
    std::uint64_t logical) {
  if (const auto hit = cached_.find(logical); hit != cached_.end()) {
    cache_.splice(cache_.begin(), cache_, hit->second);  // most recently used first
    return *hit->second;
  }
  const std::string where = file_->name() + ": byte " +
                            std::to_string(E57PagedFile::ToPhysical(logical)) + ": " + what_ + ": ";
  if (section_end_ - logical < 4)
    return Status::BadInput(where + "a packet header runs past the end of its section");
  std::uint8_t head[4];
  ASBUILT_RETURN_IF_ERROR(file_->Read(logical, head, "a data packet"));
  const std::uint64_t length = std::uint64_t{Le16(head + 2)} + 1;
  if (length > section_end_ - logical)
    return Status::BadInput(where + "a packet of " + std::to_string(length) +
                            " bytes runs past the end of its section");
  auto packet = std::make_shared<Packet>();
  packet->offset = logical;
  packet->next = logical + length;
  if (head[0] == kIndexPacket || head[0] == kEmptyPacket) {
    if (length < (head[0] == kIndexPacket ? 16u : 4u))
      return Status::BadInput(where + "an index or empty packet shorter than its header");
  } else if (head[0] == kDataPacket) {
    packet->data = true;
    if (length < 6) return Status::BadInput(where + "a data packet shorter than its header");
    packet->bytes.resize(static_cast<std::size_t>(length));
    ASBUILT_RETURN_IF_ERROR(file_->Read(logical, packet->bytes, "a data packet"));
    const std::size_t count = Le16(packet->bytes.data() + 4);
    if (count != prototype_streams_)
      return Status::BadInput(where + "a data packet with " + std::to_string(count) +
                              " bytestreams for a prototype of " +
                              std::to_string(prototype_streams_) + " fields");
    std::uint64_t at = 6 + 2 * std::uint64_t{count};
    if (at > length)
      return Status::BadInput(where + "a data packet too short for its bytestream lengths");
    packet->start.resize(count);
    packet->size.resize(count);
    for (std::size_t s = 0; s < count; ++s) {
      packet->start[s] = static_cast<std::uint32_t>(at);
      packet->size[s] = Le16(packet->bytes.data() + 6 + 2 * s);
      at += packet->size[s];
    }
    if (at > length)
      return Status::BadInput(where + "the bytestream buffers of a data packet add up to " +
                              std::to_string(at) + " bytes, more than its length " +
                              std::to_string(length));
  } else {
    return Status::BadInput(where + "unknown packet type " + std::to_string(head[0]));
  }
  const std::size_t bytes = packet->bytes.size() + sizeof(Packet);
  while (!cache_.empty() && cache_bytes_ + bytes > kCacheBytes) {
    cache_bytes_ -= cache_.back()->bytes.size() + sizeof(Packet);
    cached_.erase(cache_.back()->offset);
    cache_.pop_back();
  }
  cache_.push_front(packet);
  cached_[logical] = cache_.begin();
  cache_bytes_ += bytes;
  return std::shared_ptr<const Packet>(packet);
}

// Moves `cursor` to the next data packet with bytes of its stream.
Status E57VectorReader::Advance(Cursor& cursor) {
  while (true) {
    if (cursor.next >= section_end_) {
      const unsigned bits = fields_[static_cast<std::size_t>(
                                        std::find(streams_.begin(), streams_.end(), cursor.stream) -
                                        streams_.begin())]
                                .bits;
      return Status::BadInput(
          file_->name() + ": byte " + std::to_string(E57PagedFile::ToPhysical(section_begin_)) +
          ": " + what_ + " declares " + std::to_string(record_count_) +
          " records, but bytestream " + std::to_string(cursor.stream) + " ends after record " +
          std::to_string(bits ? cursor.consumed_bits / bits : 0) +
          " (the data is shorter than "
          "the record count)");
    }
    ASBUILT_ASSIGN_OR_RETURN(std::shared_ptr<const Packet> packet, LoadPacket(cursor.next));
    cursor.next = packet->next;
    if (!packet->data || packet->size[cursor.stream] == 0) continue;
    cursor.pos = packet->start[cursor.stream];
    cursor.end = cursor.pos + packet->size[cursor.stream];
    cursor.packet = std::move(packet);
    return Status::Ok();
  }
}

Status E57VectorReader::Take(Cursor& cursor, std::uint64_t bits, E57BitRun& run) {
  const unsigned first_bit = cursor.bit;
  run.first_bit = first_bit;
  const std::uint64_t need = (first_bit + bits + 7) / 8;
  run.bytes.clear();
  run.bytes.reserve(static_cast<std::size_t>(need + kPadding));
  while (run.bytes.size() < need) {
    if (cursor.pos >= cursor.end) {
      ASBUILT_RETURN_IF_ERROR(Advance(cursor));
    }
    const std::size_t take = std::min<std::size_t>(
        cursor.end - cursor.pos, static_cast<std::size_t>(need - run.bytes.size()));
    const std::uint8_t* from = cursor.packet->bytes.data() + cursor.pos;
    run.bytes.insert(run.bytes.end(), from, from + take);
    cursor.pos += take;
  }
  cursor.consumed_bits += bits;
  const unsigned end_bit = static_cast<unsigned>((first_bit + bits) % 8);
  // A partly consumed last byte is read again by the next run (it came from the current packet).
  if (end_bit != 0 && need > 0) --cursor.pos;
  cursor.bit = end_bit;
  run.bytes.insert(run.bytes.end(), kPadding, 0);
  return Status::Ok();
}

Status E57VectorReader::Read(std::uint64_t records, std::vector<E57BitRun>& runs) {
  if (records > records_left()) return Status::Internal(what_ + ": read past the record count");
  runs.resize(cursors_.size());
  for (std::size_t k = 0; k < cursors_.size(); ++k) {
    if (fields_[k].bits == 0) {
      runs[k].bytes.assign(kPadding, 0);
      runs[k].first_bit = 0;
      continue;
    }
    ASBUILT_RETURN_IF_ERROR(Take(*cursors_[k], records * fields_[k].bits, runs[k]));
  }
  next_record_ += records;
  return Status::Ok();
}

void DecodeRawIntegers(const E57Field& field, E57BitView run, std::size_t first, std::size_t count,
                       std::int64_t* out) {
  const std::uint64_t minimum = static_cast<std::uint64_t>(field.minimum);
  if (field.bits == 0) {
    std::fill_n(out, count, field.minimum);
    return;
  }
  const std::uint8_t* p = run.bytes;
  std::uint64_t bit = run.first_bit + std::uint64_t{first} * field.bits;
  for (std::size_t i = 0; i < count; ++i, bit += field.bits)
    out[i] = static_cast<std::int64_t>(Bits(p, bit, field.bits) + minimum);
}

void DecodeField(const E57Field& field, E57BitView run, std::size_t first, std::size_t count,
                 double* out) {
  const std::uint8_t* p = run.bytes;
  switch (field.type) {
    case E57FieldType::kFloat:
      p += 4 * first;
      for (std::size_t i = 0; i < count; ++i) {
        float v;
        std::memcpy(&v, p + 4 * i, 4);
        out[i] = v;
      }
      return;
    case E57FieldType::kDouble:
      std::memcpy(out, p + 8 * first, 8 * count);
      return;
    case E57FieldType::kInteger:
    case E57FieldType::kScaledInteger: {
      const bool scaled = field.type == E57FieldType::kScaledInteger;
      const std::uint64_t minimum = static_cast<std::uint64_t>(field.minimum);
      std::uint64_t bit = run.first_bit + std::uint64_t{first} * field.bits;
      for (std::size_t i = 0; i < count; ++i, bit += field.bits) {
        const auto raw =
            static_cast<std::int64_t>((field.bits ? Bits(p, bit, field.bits) : 0) + minimum);
        out[i] = scaled ? static_cast<double>(raw) * field.scale + field.offset
                        : static_cast<double>(raw);
      }
      return;
    }
    case E57FieldType::kString:
      std::fill_n(out, count, 0.0);
      return;
  }
}

}  // namespace asbuilt
