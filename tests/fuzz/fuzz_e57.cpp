// libFuzzer target: the E57 reader — XML section, compressed vector sections, scan readers —
// on arbitrary bytes. The harness rewrites the checksum of every page and the header's file
// length before reading, so mutations reach the layers above the page checks (those are covered
// by the unit tests); the real files in ../shared/data/real/e57 make a good seed corpus.
// Bad input must come back as a Status.
#include <cstdint>
#include <cstring>
#include <vector>

#include "engine/ingest/formats/e57_pages.hpp"
#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "tests/fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asbuilt;
  std::vector<std::uint8_t> bytes(data, data + size / kE57PageSize * kE57PageSize);
  if (bytes.size() < kE57PageSize) return 0;
  const std::uint64_t length = bytes.size();
  std::memcpy(bytes.data() + 16, &length, 8);  // filePhysicalLength
  for (std::size_t page = 0; page < bytes.size(); page += kE57PageSize) {
    const std::uint32_t crc = Crc32c({bytes.data() + page, kE57PagePayload});
    for (int i = 0; i < 4; ++i)
      bytes[page + kE57PagePayload + static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>(crc >> (24 - 8 * i));
  }
  fuzz::InputFile file(bytes.data(), bytes.size());
  if (!file.ok()) return 0;
  auto opened = E57File::Open(file.path(), "fuzz.e57", 1u << 20);
  if (!opened.ok()) return 0;
  const std::shared_ptr<const E57File> e57 = *opened;
  for (std::size_t s = 0; s < e57->document().scans.size() && s < 8; ++s) {
    auto reader = E57File::OpenScan(e57, s);
    if (!reader.ok()) continue;
    PassOptions options;
    options.threads = 1;
    options.chunk_bytes = 1u << 12;
    std::uint64_t points = 0;
    for (const bool indices : {true, false}) {
      if (indices && !(*reader)->SetIndicesOnly(true)) continue;
      (void)ForEachBatch(
          **reader, options, [](PointBatch&) { return Status::Ok(); },
          [&points](PointBatch& batch) {
            points += batch.size();
            return Status::Ok();
          });
      (*reader)->SetIndicesOnly(false);
      (void)(*reader)->Rewind();
    }
  }
  return 0;
}
