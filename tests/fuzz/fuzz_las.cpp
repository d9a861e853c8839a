// libFuzzer target: the LAS reader (header, variable length records, point records of every
// format) opened on arbitrary bytes and read through one full pass. Bad input must come back as
// a Status.
#include <cstdint>

#include "engine/ingest/formats/las_format.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "tests/fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asbuilt;
  fuzz::InputFile file(data, size);
  if (!file.ok()) return 0;
  auto reader = OpenLasReader(file.path(), "fuzz.las");
  if (!reader.ok()) return 0;
  PassOptions options;
  options.threads = 1;
  options.chunk_bytes = 1u << 12;
  std::uint64_t points = 0;
  (void)ForEachBatch(
      **reader, options, [](PointBatch&) { return Status::Ok(); },
      [&points](PointBatch& batch) {
        points += batch.size();
        return Status::Ok();
      });
  return 0;
}
