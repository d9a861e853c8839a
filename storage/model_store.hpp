// ModelStore: the archive's feature model (storage/feature.hpp) as versioned records in the
// `meta` database (DESIGN.md §7) — every edit one new version, written in ONE LMDB transaction,
// so an edit is either wholly there or not at all, and undo and crash safety come from the store.
//
// Owns: the model's key range (all keys private to model_store.cpp; big-endian numbers):
//   "model/head"                       ModelHead: current version, next version id, next feature id
//   "model/version/" + version:u64     ModelVersion: parent, description, time, ids changed
//   "model/feature/" + id:u64 + version:u64   FeatureRecord: the feature as that version left
//                                      it, or its removal (storage/feature_codec.hpp)
// the rules of versions, and the validation of every edit before it is written.
//
// Versions. Each edit writes version `next` (ids increase and are never reused) whose parent is
// the head, and moves the head to it. `UndoModelEdit` moves the head to the head's parent;
// `RedoModelEdit` moves it forward again to the version undone last. Redo is possible only until
// the next edit: an edit made at a head that has undone versions after it deletes those versions
// (and their feature records) in the same transaction. So the stored versions always form one
// chain in id order, and the model at version V is, for each feature id, its last record with a
// version ≤ V (absent when that record is a removal).
//
// Feature ids: unique in the model and never reused, not even after undo (ModelHead's
// next_feature_id only grows). A caller making features takes ids from ReadModelHead's
// next_feature_id up (so new features can name each other in connections and Booleans).
//
// Validation (storage/model_validation.hpp): the model an edit would make is checked whole —
// parameters finite and in range, connections to existing features and recorded both ways,
// Boolean operands present and consumed by that Boolean only — and an edit that fails is refused
// with kInvalidArgument naming the feature and what is wrong, leaving the archive byte-identical.
// A source naming a scan the archive lacks is refused when the edit brings it in; a scan removed
// later leaves its features as they are, and ScansMissingFrom (model_validation.hpp) lists them
// (`asbuilt model list` reports them).
// Thread-safety: free functions. Writes of one process take turns (a mutex); each is a
// read-check-write transaction guarded by the head record (TileStore::ApplyIfUnchanged), so an
// editor in another process never makes an edit vanish: a write that finds the head moved
// backs off, re-reads and re-validates (16 tries, then kIoError). The CLI also holds the
// archive lock (engine/run/archive_lock.hpp) for each edit.
// REQUIRES (writers): no snapshot of the calling thread is open (the map may need to grow).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/feature.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct ModelHead {
  std::uint64_t head = 0;  // the current version; 0: the empty model, no edit yet (or all undone)
  std::uint64_t next_version = 1;
  std::uint64_t next_feature_id = 1;
  friend bool operator==(const ModelHead&, const ModelHead&) = default;
};

struct ModelVersion {
  std::uint64_t id = 0;
  std::uint64_t parent = 0;
  std::string description;  // "add pipe 12", "move 3 features"
  std::int64_t time_unix_ms = 0;
  std::vector<std::uint64_t> added, replaced, removed;  // feature ids, ascending
  friend bool operator==(const ModelVersion&, const ModelVersion&) = default;
};

// The features of one version, ascending by id.
struct FeatureModel {
  std::uint64_t version = 0;
  std::vector<Feature> features;
  // The feature with `id`, or nullptr.
  const Feature* Find(std::uint64_t id) const;
};

// One edit: what it adds (ids ≥ next_feature_id, unique), replaces and removes (ids present at
// the head). An id may appear in one list only; an empty edit is refused.
struct ModelEdit {
  std::string description;
  std::vector<Feature> added;
  std::vector<Feature> replaced;
  std::vector<std::uint64_t> removed;
};

Result<ModelHead> ReadModelHead(const ReadSnapshot& snapshot);
// The model at the head, or at `version` (a stored version, or 0 for the empty model; kNotFound
// naming it otherwise). kCorruption naming the record when a record does not decode.
Result<FeatureModel> ReadModel(const ReadSnapshot& snapshot,
                               std::optional<std::uint64_t> version = std::nullopt);
Result<std::optional<ModelVersion>> ReadModelVersion(const ReadSnapshot& snapshot,
                                                     std::uint64_t version);
// Every stored version in id order: the head's ancestry, then the undone versions after it.
Result<std::vector<ModelVersion>> ReadModelHistory(const ReadSnapshot& snapshot);

// Decodes every record of the model (head, versions, features of every version) and checks that
// the head's version is stored and each record is the one its key names: the problems found, one
// a record (`asbuilt verify` reports them). Fails only when the snapshot cannot be read.
Result<std::vector<std::string>> CheckModelRecords(const ReadSnapshot& snapshot);

// Validates and writes `edit` as a new version; returns it. kInvalidArgument (nothing written)
// when the edit is invalid.
Result<ModelVersion> ApplyModelEdit(TileStore& store, const ModelEdit& edit);
// The same on the base of an archive whose scans lie in several stores (an unmerged archive's
// base and shards, engine/archive/archive_federation.hpp, where the model lives in the base):
// new sources are checked against `archive_scans`, the ids of every store's scans.
Result<ModelVersion> ApplyModelEdit(TileStore& store, const ModelEdit& edit,
                                    const std::vector<std::uint32_t>& archive_scans);
// Moves the head to its parent; returns the version undone. kInvalidArgument when at version 0.
Result<ModelVersion> UndoModelEdit(TileStore& store);
// Moves the head to the version undone last; returns it. kInvalidArgument when there is none.
Result<ModelVersion> RedoModelEdit(TileStore& store);

}  // namespace asbuilt
