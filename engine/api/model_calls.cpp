#include "engine/api/model_calls.hpp"

#include <cmath>

#include "engine/run/archive_lock.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt::api {
namespace {

Status Missing(const char* call) {
  return Status::Unsupported(std::string("this server was started without the feature model's "
                                         "functions; it cannot answer ") +
                             call);
}

std::string VersionAnswer(const ModelFunctions& functions, const char* key,
                          const ModelVersion& version, std::uint64_t head) {
  return std::string("{\"") + key + "\": " + functions.version_json(version) +
         ", \"head\": " + std::to_string(head) + "}";
}

}  // namespace

Result<std::string> ModelDocument(const TileStore& store, const ModelFunctions& functions,
                                  std::optional<std::uint64_t> version) {
  if (!functions.model_json) return Missing("model");
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot, version));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(snapshot));
  std::vector<std::uint32_t> scan_ids;
  for (const ScanInfo& scan : scans)
    scan_ids.push_back(scan.id);
  return functions.model_json(model, ScansMissingFrom(model.features, scan_ids));
}

Result<std::string> HistoryDocument(const TileStore& store, const ModelFunctions& functions) {
  if (!functions.history_json) return Missing("modelHistory");
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const ModelHead head, ReadModelHead(snapshot));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ModelVersion> versions, ReadModelHistory(snapshot));
  return functions.history_json(head, versions);
}

Result<AppliedEdit> ApplyEdit(TileStore& store, const std::string& archive, const EditMaker& make) {
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(archive, "model"));
  ModelHead head;
  FeatureModel model;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(head, ReadModelHead(snapshot));
    ASBUILT_ASSIGN_OR_RETURN(model, ReadModel(snapshot, std::nullopt));
  }  // closed: the edit may grow the map
  AppliedEdit applied;
  ASBUILT_ASSIGN_OR_RETURN(applied.edit, make(model, head));
  ASBUILT_ASSIGN_OR_RETURN(applied.version, ApplyModelEdit(store, applied.edit));
  return applied;
}

Result<std::string> EditModel(TileStore& store, const std::string& archive,
                              const ModelFunctions& functions, std::string_view json) {
  if (!functions.edit_from_json || !functions.version_json) return Missing("editModel");
  ASBUILT_ASSIGN_OR_RETURN(
      const AppliedEdit applied,
      ApplyEdit(store, archive,
                [&](const FeatureModel&, const ModelHead& head) -> Result<ModelEdit> {
                  return functions.edit_from_json(json, head);
                }));
  return VersionAnswer(functions, "version", applied.version, applied.version.id);
}

Result<std::string> UndoRedoModel(TileStore& store, const std::string& archive,
                                  const ModelFunctions& functions, bool undo) {
  if (!functions.version_json) return Missing(undo ? "undoModel" : "redoModel");
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(archive, "model"));
  ASBUILT_ASSIGN_OR_RETURN(const ModelVersion version,
                           undo ? UndoModelEdit(store) : RedoModelEdit(store));
  return VersionAnswer(functions, undo ? "undone" : "redone", version,
                       undo ? version.parent : version.id);
}

Result<ModelMeshes> MeshModel(const TileStore& store, const ModelFunctions& functions,
                              std::optional<std::uint64_t> version,
                              const std::vector<std::uint64_t>& ids, double chordal_tolerance,
                              std::uint64_t max_bytes, bool* too_large) {
  if (!functions.mesh) return Missing("modelMesh");
  if (!(chordal_tolerance > 0 && chordal_tolerance <= 1))
    return Status::InvalidArgument("chordal tolerance " + std::to_string(chordal_tolerance) +
                                   " m is not in (0, 1] m");
  FeatureModel model;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(model, ReadModel(snapshot, version));
  }
  std::vector<const Feature*> chosen;
  if (ids.empty()) {
    for (const Feature& f : model.features)
      if (f.consumed_by == 0) chosen.push_back(&f);
  } else {
    for (const std::uint64_t id : ids) {
      const Feature* f = model.Find(id);
      if (!f)
        return Status::NotFound("feature " + std::to_string(id) + " is not in model version " +
                                std::to_string(model.version));
      chosen.push_back(f);
    }
  }
  ModelMeshes out;
  out.version = model.version;
  std::uint64_t bytes = 0;
  for (const Feature* f : chosen) {
    ASBUILT_ASSIGN_OR_RETURN(FeatureMeshData mesh,
                             functions.mesh(*f, model.features, chordal_tolerance));
    mesh.id = f->id;
    bytes += mesh.vertices.size() * 4 + mesh.triangles.size() * 4 + 64;
    if (bytes > max_bytes) {
      *too_large = true;
      return Status::InvalidArgument(
          "the meshes of " + std::to_string(chosen.size()) + " features take more than the " +
          std::to_string(max_bytes >> 20) +
          " MiB one answer may hold; ask for fewer features or a coarser tolerance");
    }
    out.meshes.push_back(std::move(mesh));
  }
  return out;
}

}  // namespace asbuilt::api
