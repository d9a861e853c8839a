// The model calls of the query server (Archive.model, modelHistory, modelMesh; Writer.editModel,
// undoModel, redoModel) as plain functions over the store: what each reads or writes, in which
// snapshot, and the documents they answer (made by the ModelFunctions the tools layer gives).
// Internal to the server library; archive_service.cpp runs them on workers.
//
// Edits take the archive lock (engine/run/archive_lock.hpp) as `asbuilt model` does, read the
// head, parse the edit against it and write it (storage/model_store.hpp validates it whole: a
// refused edit leaves the archive as it was).
// Thread-safety: free functions; call them from a thread with no snapshot open.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/api/model_functions.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::api {

// The model at the head or `version`, as model_json makes it.
Result<std::string> ModelDocument(const TileStore& store, const ModelFunctions& functions,
                                  std::optional<std::uint64_t> version);
Result<std::string> HistoryDocument(const TileStore& store, const ModelFunctions& functions);

// Builds an edit from the model at the head and its head record (for new ids).
using EditMaker =
    std::function<Result<ModelEdit>(const FeatureModel& model, const ModelHead& head)>;

struct AppliedEdit {
  ModelEdit edit;
  ModelVersion version;
};

// Takes the archive lock as `asbuilt model` does, reads the head model, builds the edit with
// `make` and writes it as one version (the store validates it whole first). Every edit of the
// query server and of the studio goes through here.
Result<AppliedEdit> ApplyEdit(TileStore& store, const std::string& archive, const EditMaker& make);

// {"version": {the version written}, "head": id}.
Result<std::string> EditModel(TileStore& store, const std::string& archive,
                              const ModelFunctions& functions, std::string_view json);
// {"undone"|"redone": {the version}, "head": id}.
Result<std::string> UndoRedoModel(TileStore& store, const std::string& archive,
                                  const ModelFunctions& functions, bool undo);

struct ModelMeshes {
  std::uint64_t version = 0;
  std::vector<FeatureMeshData> meshes;
};

// The meshes of `ids` (empty: every feature that is a part of its own, not consumed by a
// Boolean) of the model at the head or `version`. kNotFound naming an id the model lacks,
// kInvalidArgument for a tolerance that is not in (0, 1] m; a feature whose solid cannot be made
// fails the call with its error. When the meshes take more than `max_bytes` (the call's answer
// limit, checked as they are made) kInvalidArgument with `*too_large` set.
Result<ModelMeshes> MeshModel(const TileStore& store, const ModelFunctions& functions,
                              std::optional<std::uint64_t> version,
                              const std::vector<std::uint64_t>& ids, double chordal_tolerance,
                              std::uint64_t max_bytes, bool* too_large);

}  // namespace asbuilt::api
