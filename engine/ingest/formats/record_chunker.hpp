// RecordChunker: the body of a scan file that holds a run of records — text lines (PLY and PCD
// ascii, XYZ) or fixed-size binary records (PLY and PCD binary, LAS) — cut into RawChunks of whole
// records by a reader's serial stage.
//
// Owns: the source under the body (a TextSource for text, a ByteSource for binary), the records
// left of the declared count and the index of the next one, and the error when the file ends
// before the count. A reader keeps what is its own (elements to read past before and after the
// records, the check of what follows them) and reaches the source through text() or bytes().
// Thread-safety: one thread at a time (the serial read stage).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/sources/byte_source.hpp"
#include "engine/ingest/sources/text_source.hpp"

namespace asbuilt {

class RecordChunker {
 public:
  // The records of a text body that has no declared count: up to the end of the file (XYZ).
  static constexpr std::uint64_t kToEnd = std::numeric_limits<std::uint64_t>::max();

  struct Body {
    std::string name;              // how messages call the file
    std::uint64_t offset = 0;      // of the first record
    std::uint64_t lines = 0;       // text: lines before `offset`
    std::uint64_t count = 0;       // records declared, or kToEnd (text only)
    std::size_t record_bytes = 0;  // binary: bytes per record
    // Messages: text "file ends after K of the N <noun> that <declared_by> declares"; binary
    // "file ends inside <what>".
    std::string noun, declared_by, what;
  };

  static Result<RecordChunker> OpenText(const std::string& path, Body body);
  // Over a text source opened already (a reader that looked at the first lines itself).
  static Result<RecordChunker> OfText(TextSource source, Body body);
  static Result<RecordChunker> OpenBinary(const std::string& path, Body body);
  // Over a byte source opened already (a reader that read the file's header through it).
  static Result<RecordChunker> OfBytes(ByteSource source, Body body);

  // To the first record (the source at the body's offset; its line count restored).
  Status Rewind();
  // The next run of whole records, about `max_bytes` (at least one record), from the source's
  // position; false when the declared count has been handed out (or, kToEnd, at end of file).
  Result<bool> Next(RawChunk& chunk, std::size_t max_bytes);

  std::uint64_t left() const { return left_; }
  std::uint64_t next_index() const { return next_index_; }
  // Bytes from the body's offset to the end of the file.
  std::uint64_t data_bytes() const;
  // The file offset of the body (where data_bytes() start).
  std::uint64_t data_offset() const { return body_.offset; }
  bool is_text() const { return text_ != nullptr; }
  TextSource* text() { return text_.get(); }
  ByteSource* bytes() { return bytes_.get(); }

 private:
  explicit RecordChunker(Body body) : body_(std::move(body)) {}

  Body body_;
  std::unique_ptr<TextSource> text_;
  std::unique_ptr<ByteSource> bytes_;
  std::uint64_t left_ = 0, next_index_ = 0;
};

}  // namespace asbuilt
