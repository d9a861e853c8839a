// libFuzzer target: the PTX reading chain of ingest — headers, point lines, quantisation, bands
// and tiles — on arbitrary bytes, without a store. Bad input must come back as a Status.
#include <cstdint>
#include <memory>

#include "engine/ingest/lattice_builder.hpp"
#include "engine/ingest/ptx_format.hpp"
#include "engine/ingest/text_source.hpp"
#include "index/tile_grid.hpp"
#include "tests/fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asbuilt;
  fuzz::InputFile file(data, size);
  if (!file.ok()) return 0;
  auto source = TextSource::Open(file.path());
  if (!source.ok()) return 0;
  for (int scan = 0; scan < 4; ++scan) {
    auto at_end = source->AtEndIgnoringBlankLines();
    if (!at_end.ok() || *at_end) return 0;
    PtxHeader header;
    if (!ReadPtxHeader(*source, header).ok()) return 0;
    ScanInfo info;
    info.columns = header.columns;
    info.rows = header.rows;
    info.tile_size = 16;
    info.pose = header.pose;
    if (!TileGrid::Create(info.columns, info.rows, info.tile_size, false).ok()) return 0;
    // Huge declared grids are refused by ingest's memory check; keep the harness as bounded.
    if (std::uint64_t{info.tile_size} * info.rows > (1u << 20)) return 0;
    LatticeBuilder builder(info, 1e-4, 0, {}, {});
    while (!builder.complete()) {
      std::string text;
      const std::uint64_t first_line = source->line_number();
      auto taken = source->TakeLines(builder.LinesToBandEnd(), 1u << 16, text);
      if (!taken.ok() || *taken == 0) return 0;
      PtxPoints points;
      if (!ParsePtxPoints(text, first_line, file.path(), points).ok()) return 0;
      QuantizedPoints quantized;
      QuantizePoints(points, 1e-4, info.pose, quantized);
      std::unique_ptr<Band> band;
      if (!builder.Add(quantized, band).ok()) return 0;
      if (band) (void)BuildBandTiles(*band, builder.scan(), 1e-4);
    }
    (void)builder.FinishedScan();
  }
  return 0;
}
