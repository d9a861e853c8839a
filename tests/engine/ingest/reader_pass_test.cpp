// RunPass: batches are placed, and the bands they close committed, in file order whatever the
// threads; the first error in the file is the one reported (a reader's own after an earlier
// chunk's parse error); a raised cancel flag stops taking chunks without an error.
#include "engine/ingest/pipeline/reader_pass.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace asbuilt {
namespace {

// Chunks of 10 points; chunk `bad_parse` fails to parse, reading fails at chunk `bad_read`; the
// even chunks parse slowly, so later chunks overtake them.
class FakeReader final : public PointReader {
 public:
  FakeReader(std::uint64_t chunks, std::uint64_t bad_parse, std::uint64_t bad_read)
      : chunks_(chunks), bad_parse_(bad_parse), bad_read_(bad_read) {}

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t /*max_bytes*/) override {
    if (next_ == chunks_) return false;
    if (next_ == bad_read_) return Status::BadInput("f: chunk " + std::to_string(next_) + " read");
    chunk.first_index = 10 * next_;
    chunk.count = 10;
    chunk.end_offset = 100 * ++next_;
    return true;
  }
  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    if ((chunk.first_index / 10) % 2 == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (chunk.first_index / 10 == bad_parse_)
      return Status::BadInput("f: chunk " + std::to_string(bad_parse_) + " parse");
    out.valid.assign(chunk.count, 1);
    out.xyz.assign(3 * chunk.count, 1.0);
    return Status::Ok();
  }
  Status Rewind() override {
    next_ = 0;
    return Status::Ok();
  }
  std::uint64_t data_bytes() const override { return 100 * chunks_; }

 private:
  std::uint64_t chunks_, bad_parse_, bad_read_, next_ = 0;
};

constexpr std::uint64_t kNever = ~0ull;

// Closes one band per batch, numbered by the batch's first point.
class RecordingStages final : public PassStages {
 public:
  Status Decode(PointBatch& batch) override {
    batch.q.assign(3 * batch.size(), 5);
    return Status::Ok();
  }
  Status Place(PointBatch& batch, std::vector<BandUnit>& closed) override {
    placed.push_back(batch.first_index);
    BandUnit unit;
    unit.first_column = static_cast<std::uint32_t>(batch.first_index);
    unit.end_row = static_cast<std::uint32_t>(batch.q.size());
    closed.push_back(std::move(unit));
    return Status::Ok();
  }
  Status Finish(BandUnit& unit) override {
    if ((unit.first_column / 10) % 3 == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    unit.stats.points = unit.end_row / 3;
    return Status::Ok();
  }
  Status Commit(BandUnit& unit) override {
    committed.push_back(unit.first_column);
    points += unit.stats.points;
    return Status::Ok();
  }
  std::vector<std::uint64_t> placed;
  std::vector<std::uint32_t> committed;
  std::uint64_t points = 0;
};

TEST(ReaderPass, PlacesAndCommitsInFileOrderAtAnyThreadCount) {
  for (unsigned threads : {1u, 2u, 4u}) {
    FakeReader reader(40, kNever, kNever);
    RecordingStages stages;
    PassOptions options;
    options.threads = threads;
    ASSERT_TRUE(RunPass(reader, options, stages).ok());
    ASSERT_EQ(stages.placed.size(), 40u) << threads;
    for (std::uint64_t i = 0; i < 40; ++i) {
      EXPECT_EQ(stages.placed[i], 10 * i);
      EXPECT_EQ(stages.committed[i], 10 * i);
    }
    EXPECT_EQ(stages.points, 400u);
  }
}

TEST(ReaderPass, TheFirstErrorInTheFileIsReported) {
  {
    // A parse error in chunk 5 comes before the read error at chunk 7.
    FakeReader reader(40, 5, 7);
    RecordingStages stages;
    const Status status = RunPass(reader, PassOptions{}, stages);
    EXPECT_EQ(status.message(), "f: chunk 5 parse");
    EXPECT_EQ(stages.placed.size(), 5u);  // chunks 0..4, none after the bad one
  }
  {
    FakeReader reader(40, 9, 3);
    RecordingStages stages;
    EXPECT_EQ(RunPass(reader, PassOptions{}, stages).message(), "f: chunk 3 read");
  }
  {
    // ForEachBatch: the serial callback's error ends the pass.
    FakeReader reader(40, kNever, kNever);
    std::uint64_t seen = 0;
    const Status status = ForEachBatch(reader, PassOptions{}, nullptr, [&](PointBatch& b) {
      ++seen;
      return b.first_index == 60 ? Status::BadInput("stop at 60") : Status::Ok();
    });
    EXPECT_EQ(status.message(), "stop at 60");
    EXPECT_EQ(seen, 7u);
  }
}

TEST(ReaderPass, ARaisedCancelStopsTakingChunksWithoutAnError) {
  FakeReader reader(1000, kNever, kNever);
  std::atomic<bool> cancel{false};
  PassOptions options;
  options.cancel = &cancel;
  std::uint64_t seen = 0;
  const Status status = ForEachBatch(reader, options, nullptr, [&](PointBatch&) {
    if (++seen == 5) cancel = true;
    return Status::Ok();
  });
  EXPECT_TRUE(status.ok()) << status.ToString();
  EXPECT_GE(seen, 5u);
  EXPECT_LT(seen, 1000u);  // at most the chunks already in flight follow
}

}  // namespace
}  // namespace asbuilt
