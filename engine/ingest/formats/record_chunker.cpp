#include "engine/ingest/formats/record_chunker.hpp"

#include <algorithm>

namespace asbuilt {

Result<RecordChunker> RecordChunker::OpenText(const std::string& path, Body body) {
  ASBUILT_ASSIGN_OR_RETURN(TextSource text, TextSource::Open(path));
  return OfText(std::move(text), std::move(body));
}

Result<RecordChunker> RecordChunker::OfText(TextSource source, Body body) {
  RecordChunker chunker(std::move(body));
  chunker.text_ = std::make_unique<TextSource>(std::move(source));
  ASBUILT_RETURN_IF_ERROR(chunker.Rewind());
  return chunker;
}

Result<RecordChunker> RecordChunker::OpenBinary(const std::string& path, Body body) {
  ASBUILT_ASSIGN_OR_RETURN(ByteSource bytes, ByteSource::Open(path, body.name));
  return OfBytes(std::move(bytes), std::move(body));
}

Result<RecordChunker> RecordChunker::OfBytes(ByteSource source, Body body) {
  RecordChunker chunker(std::move(body));
  chunker.bytes_ = std::make_unique<ByteSource>(std::move(source));
  ASBUILT_RETURN_IF_ERROR(chunker.Rewind());
  return chunker;
}

Status RecordChunker::Rewind() {
  left_ = body_.count;
  next_index_ = 0;
  if (text_) return text_->Seek(body_.offset, body_.lines);
  return bytes_->Seek(body_.offset);
}

std::uint64_t RecordChunker::data_bytes() const {
  return (text_ ? text_->size_bytes() : bytes_->size()) - body_.offset;
}

Result<bool> RecordChunker::Next(RawChunk& chunk, std::size_t max_bytes) {
  if (left_ == 0) return false;
  chunk.first_index = next_index_;
  if (text_) {
    chunk.first_line = text_->line_number();
    chunk.first_offset = text_->offset();
    ASBUILT_ASSIGN_OR_RETURN(chunk.count, text_->TakeLines(left_, max_bytes, chunk.bytes));
    if (chunk.count == 0) {
      if (body_.count == kToEnd) return false;
      const std::uint64_t read = body_.count - left_;
      return Status::BadInput(body_.name + ": line " + std::to_string(text_->line_number()) +
                              ": file ends after " + std::to_string(read) + " of the " +
                              std::to_string(body_.count) + " " + body_.noun + " that " +
                              body_.declared_by + " declares");
    }
    chunk.end_offset = text_->offset();
    chunk.end_line = text_->line_number() - 1;
  } else {
    const std::uint64_t fit = std::max<std::uint64_t>(1, max_bytes / body_.record_bytes);
    chunk.count = std::min(left_, fit);
    chunk.first_offset = bytes_->offset();
    ASBUILT_RETURN_IF_ERROR(bytes_->Read(static_cast<std::size_t>(chunk.count) * body_.record_bytes,
                                         chunk.bytes, body_.what.c_str()));
    chunk.end_offset = bytes_->offset();
  }
  if (body_.count != kToEnd) left_ -= chunk.count;
  next_index_ += chunk.count;
  return true;
}

}  // namespace asbuilt
