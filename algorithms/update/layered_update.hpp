// UpdateLayers: seed 001 §5.2's update of a model made of layers — each layer a closed mesh, its
// own solid, the layers sharing their internal boundaries (S² = S^A ∪ S^B ∪ …, "S² preserves its
// internal boundaries between layers") — by the same regions G_i*, layer by layer: each layer
// H_k = L_k − G* (UpdateSolid), so every H_k is closed and valid and the internal boundaries stay
// where the layers meet outside G*.
//
// Owns: applying the regions to every layer (a removed region need not reach every layer; an added
// region joins the one layer it touches), the per-layer and per-region volumes. Thread-safety: pure
// function.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/solid_boolean.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct Layer {
  TriangleMesh mesh;
  std::string name;  // "layer K" (from 1) when empty
};

struct LayeredUpdate {
  std::vector<SolidUpdate> layers;             // H_k, as given; a layer no region reaches is copied
  std::vector<RegionChange> regions;           // summed over the layers (touched: by any)
  double volume_before = 0, volume_after = 0;  // Σ over the layers
};

// The layers of `layers` updated by `regions` (options.skip_untouched is implied per layer). Each
// layer is checked (kBadInput naming it and its pathologies); a region no layer touches is
// kBadInput
// ("region N does not touch the model"); an added region touching several layers is kUnsupported
// (which layer takes the material is not decided here); the errors of UpdateSolid otherwise, naming
// the layer.
// §5.2's check that the updated layers still make up the updated model: Σ vol(H_k) equals vol(H)
// of the whole model within `relative` (kBadInput saying both volumes otherwise).
Status CheckLayersMakeUp(const LayeredUpdate& layers, double whole_volume_after,
                         double relative = 1e-6);

Result<LayeredUpdate> UpdateLayers(std::span<const Layer> layers,
                                   std::span<const UpdateRegion> regions,
                                   const SolidUpdateOptions& options = {});

}  // namespace asbuilt
