// libFuzzer target: the PTX reading chain of ingest — headers, point lines, quantisation, bands
// and tiles — on arbitrary bytes, without a store. Bad input must come back as a Status.
#include <algorithm>
#include <cstdint>
#include <memory>

#include "engine/ingest/formats/ptx_reader.hpp"
#include "engine/ingest/pipeline/band_cutter.hpp"
#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/sources/text_source.hpp"
#include "index/tile_grid.hpp"
#include "tests/fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asbuilt;
  constexpr std::uint32_t kTile = 16;
  fuzz::InputFile file(data, size);
  if (!file.ok()) return 0;
  auto source = TextSource::Open(file.path());
  if (!source.ok()) return 0;
  PtxFile ptx(*source, kTile);
  for (int scan = 0; scan < 4; ++scan) {
    auto next = ptx.NextScan();
    if (!next.ok() || !*next) return 0;
    PointReader& reader = **next;
    const CloudHeader& header = reader.header();
    if (!TileGrid::Create(header.width, header.height, kTile, false).ok()) return 0;
    // Huge declared grids are refused by ingest's memory check; keep the harness as bounded.
    if (std::uint64_t{kTile} * header.height > (1u << 20)) return 0;
    const CloudFrame frame = CloudFrame::For(header, std::nullopt);
    TileCut cut;
    cut.tile_size = kTile;
    cut.pose = *header.viewpoint;
    cut.keep_empty_tiles = true;
    RawChunk chunk;
    PointBatch batch;
    std::unique_ptr<CellBand> band;
    while (true) {
      auto more = reader.ReadChunk(chunk, 1u << 16);
      if (!more.ok() || !*more) break;
      if (!reader.ParseChunk(chunk, batch).ok()) return 0;
      batch.first_index = chunk.first_index;
      if (!QuantiseBatch(batch, frame, 1e-4, file.path()).ok()) return 0;
      StoreIntensities(batch, 1.0f);
      // Chunks end at band ends: one band of kTile columns is filled at a time.
      const auto column = static_cast<std::uint32_t>(batch.first_index / header.height);
      const auto row = static_cast<std::uint32_t>(batch.first_index % header.height);
      const std::uint32_t first = column / kTile * kTile;
      if (!band || band->first_column() != first)
        band = std::make_unique<CellBand>(first, std::min(kTile, header.width - first), 0,
                                          header.height, true);
      band->SetRun(column, row, batch.size(), batch.q.data(), batch.levels.data(), batch.rgb.data(),
                   batch.valid.data());
      if (batch.first_index + batch.size() == std::uint64_t{band->end_column()} * header.height) {
        ScanStats stats;
        std::vector<PointTile> tiles;
        (void)CutTiles(*band, band->first_column(), band->end_column(), cut, stats, tiles);
      }
    }
  }
  return 0;
}
