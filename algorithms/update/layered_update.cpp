// §5.2 layer by layer over UpdateSolid: removed regions cut every layer they reach; an added region
// is tried against each layer and joins the one it touches.
#include "algorithms/update/layered_update.hpp"

#include <cmath>
#include <string>

#include <string>

namespace asbuilt {
namespace {

std::string LayerLabel(const Layer& layer, std::size_t k) {
  const std::string number = "layer " + std::to_string(k + 1);
  return layer.name.empty() ? number : number + " '" + layer.name + "'";
}

std::string RegionLabel(const UpdateRegion& region, std::size_t i) {
  const std::string number = "region " + std::to_string(i + 1);
  return region.name.empty() ? number : number + " '" + region.name + "'";
}

// The layer each added region joins: the one whose union with it adds material.
Result<std::vector<std::size_t>> AssignAddedRegions(std::span<const Layer> layers,
                                                    std::span<const UpdateRegion> regions,
                                                    SolidUpdateOptions options) {
  options.skip_untouched = true;
  std::vector<std::size_t> layer_of(regions.size(), layers.size());
  for (std::size_t i = 0; i < regions.size(); ++i) {
    if (regions[i].side != RegionSide::kAdded) continue;
    std::string touched;
    for (std::size_t k = 0; k < layers.size(); ++k) {
      Result<SolidUpdate> trial = UpdateSolid(layers[k].mesh, regions.subspan(i, 1), options);
      if (!trial.ok())
        return Status(trial.status().code(),
                      LayerLabel(layers[k], k) + ": " + trial.status().message());
      if (!trial.value().regions[0].touched) continue;
      if (layer_of[i] != layers.size())
        return Status::Unsupported(RegionLabel(regions[i], i) + " (added) touches " +
                                   LayerLabel(layers[layer_of[i]], layer_of[i]) + " and " +
                                   LayerLabel(layers[k], k) +
                                   ": which layer takes the added material is not decided; "
                                   "split the region by layer");
      layer_of[i] = k;
    }
  }
  return layer_of;
}

}  // namespace

Result<LayeredUpdate> UpdateLayers(std::span<const Layer> layers,
                                   std::span<const UpdateRegion> regions,
                                   const SolidUpdateOptions& options) {
  if (layers.empty()) return Status::InvalidArgument("layered update: no layers given");
  if (regions.empty()) return Status::InvalidArgument("layered update: no regions given");
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::size_t> layer_of,
                           AssignAddedRegions(layers, regions, options));
  SolidUpdateOptions per_layer = options;
  per_layer.skip_untouched = true;
  LayeredUpdate update;
  update.regions.resize(regions.size());
  for (std::size_t i = 0; i < regions.size(); ++i) {
    update.regions[i].name =
        regions[i].name.empty() ? "region " + std::to_string(i + 1) : regions[i].name;
    update.regions[i].side = regions[i].side;
    update.regions[i].touched = false;
    update.regions[i].triangles = regions[i].mesh.triangles.size();
    update.regions[i].region_volume = SignedVolume(regions[i].mesh);
  }
  for (std::size_t k = 0; k < layers.size(); ++k) {
    std::vector<UpdateRegion> mine;
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < regions.size(); ++i)
      if (regions[i].side == RegionSide::kRemoved || layer_of[i] == k) {
        mine.push_back(regions[i]);
        index.push_back(i);
      }
    Result<SolidUpdate> layer = [&]() -> Result<SolidUpdate> {
      if (!mine.empty()) return UpdateSolid(layers[k].mesh, mine, per_layer);
      SolidUpdate copy;  // no region for this layer: checked and kept as it is
      copy.mesh = layers[k].mesh;
      ASBUILT_ASSIGN_OR_RETURN(copy.report, CheckMeshValidity(copy.mesh));
      if (!copy.report.Valid())
        return Status::BadInput("is not a valid solid mesh (seed 001 3.2.2.2): " +
                                copy.report.Summary());
      copy.volume_before = copy.volume_after = SignedVolume(copy.mesh);
      return copy;
    }();
    if (!layer.ok())
      return Status(layer.status().code(),
                    LayerLabel(layers[k], k) + ": " + layer.status().message());
    for (std::size_t j = 0; j < index.size(); ++j) {
      RegionChange& total = update.regions[index[j]];
      const RegionChange& here = layer.value().regions[j];
      total.touched = total.touched || here.touched;
      total.volume += here.volume;
    }
    update.volume_before += layer.value().volume_before;
    update.volume_after += layer.value().volume_after;
    update.layers.push_back(std::move(layer).value());
  }
  for (std::size_t i = 0; i < regions.size(); ++i)
    if (!update.regions[i].touched)
      return Status::BadInput(RegionLabel(regions[i], i) + " does not touch the model");
  return update;
}

Status CheckLayersMakeUp(const LayeredUpdate& layers, double whole_volume_after,
                         double relative) {
  const double sum = layers.volume_after;
  if (std::abs(sum - whole_volume_after) <= relative * std::abs(whole_volume_after))
    return Status::Ok();
  return Status::BadInput("the layers' updated volumes add up to " + std::to_string(sum) +
                          " m3, the updated model has " + std::to_string(whole_volume_after) +
                          " m3 (more than " + std::to_string(relative) +
                          " relative apart): the layers do not make up the model");
}

}  // namespace asbuilt
