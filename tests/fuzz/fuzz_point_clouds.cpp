// libFuzzer target: the PLY, PCD, XYZ and PTS readers (one byte of the input picks the reader),
// each opened on arbitrary bytes and read through one full pass. Bad input must come back as a
// Status.
#include <cstdint>

#include "engine/ingest/formats/pcd_format.hpp"
#include "engine/ingest/formats/ply_format.hpp"
#include "engine/ingest/formats/pts_format.hpp"
#include "engine/ingest/formats/xyz_format.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "engine/ingest/sources/lzf.hpp"
#include "tests/fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asbuilt;
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 5;
  ++data;
  --size;
  if (which == 3) {  // LZF on its own, output size from the first two bytes
    if (size < 2) return 0;
    std::vector<std::uint8_t> out(std::size_t{data[0]} << 8 | data[1]);
    (void)LzfDecompress({data + 2, size - 2}, out);
    return 0;
  }
  fuzz::InputFile file(data, size);
  if (!file.ok()) return 0;
  Result<std::unique_ptr<PointReader>> reader =
      which == 0   ? OpenPlyReader(file.path(), "fuzz.ply")
      : which == 1 ? OpenPcdReader(file.path(), "fuzz.pcd", 64u << 20)
      : which == 4 ? OpenPtsReader(file.path(), "fuzz.pts")
                   : OpenXyzReader(file.path(), "fuzz.xyz");
  if (!reader.ok()) return 0;
  PassOptions options;
  options.threads = 1;
  options.chunk_bytes = 1u << 16;
  std::uint64_t points = 0;
  (void)ForEachBatch(
      **reader, options, [](PointBatch&) { return Status::Ok(); },
      [&points](PointBatch& batch) {
        points += batch.size();
        return Status::Ok();
      });
  return 0;
}
