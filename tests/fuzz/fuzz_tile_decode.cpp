// libFuzzer target: stored blobs are untrusted. Every decoder of a stored value must return a
// Status, never crash, hang or allocate without bound, whatever the bytes.
#include <cstdint>
#include <span>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/blob_codec.hpp"
#include "storage/feature_codec.hpp"
#include "storage/layer_tile.hpp"
#include "storage/mesh_tile.hpp"
#include "storage/point_tile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> blob(data, size);
  // A small ceiling keeps each run fast; the codec's own bound is what is under test.
  (void)asbuilt::DecodePointTile(blob, 1u << 22);
  (void)asbuilt::DecodeLayerTile(blob, 1u << 22);
  (void)asbuilt::DecodeMeshTile(blob, 1u << 22);
  (void)asbuilt::DecodeSourceProgress(blob);
  (void)asbuilt::DecodeStoredFeature(blob, "fuzz");
  std::vector<std::uint8_t> out;
  (void)asbuilt::DecodeBlob(blob, out, 1u << 22);
  return 0;
}
