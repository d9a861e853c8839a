// Where the simulator's bytes go: a file, standard output (a pipe into `asbuilt ingest`), or
// memory (tests).
//
// Owns: the ByteSink interface and its file and string implementations.
// Thread-safety: a sink is used by one thread at a time (the simulator's in-order writer stage).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "storage/status.hpp"

namespace asbuilt::sim {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual Status Write(std::string_view bytes) = 0;
  // Flushes and releases; errors that surface only here (disk full on close) are reported.
  virtual Status Close() { return Status::Ok(); }
};

class FileSink final : public ByteSink {
 public:
  // "-" is standard output (not closed, only flushed).
  static Result<std::unique_ptr<FileSink>> Open(const std::string& path);
  ~FileSink() override;

  Status Write(std::string_view bytes) override;
  Status Close() override;
  std::uint64_t bytes_written() const { return bytes_written_; }

 private:
  FileSink(std::FILE* file, std::string path, bool owned)
      : file_(file), path_(std::move(path)), owned_(owned) {}

  std::FILE* file_;
  std::string path_;
  bool owned_;
  std::uint64_t bytes_written_ = 0;
};

class StringSink final : public ByteSink {
 public:
  Status Write(std::string_view bytes) override {
    data_.append(bytes);
    return Status::Ok();
  }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

}  // namespace asbuilt::sim
