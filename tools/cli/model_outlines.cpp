#include "tools/cli/model_outlines.hpp"

#include "algorithms/model/construct/outline.hpp"
#include "storage/model_store.hpp"

namespace asbuilt::cli {

Result<std::vector<std::vector<Vec3>>> ModelOutlines(const TileStore& store,
                                                     std::size_t& features) {
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot));
  std::vector<std::vector<Vec3>> lines;
  for (const Feature& f : model.features)
    for (auto& line : FeatureOutline(f))
      lines.push_back(std::move(line));
  features = model.features.size();
  return lines;
}

}  // namespace asbuilt::cli
