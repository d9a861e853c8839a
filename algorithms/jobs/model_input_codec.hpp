// The text a worker of `model auto --cluster` (tools/cluster/cluster_model.hpp) hands rank 0 for
// the scans it detected: their primitives in the world frame (model_input.hpp) exactly — every
// double as its 64 bits — so the model rank 0 joins from them is the model one process joins
// from its own detection.
// Owns: that encoding (JSON; a format and version field) and its decoding.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/model/construct/model_input.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// What the modelling joins: the chosen scans and their primitives in the world frame.
struct ModelAutoInput {
  std::vector<std::uint32_t> scans;             // ids, ascending
  std::vector<ModelInputPrimitive> primitives;  // by scan, each scan's in detection's order
};

std::string EncodeModelInput(const ModelAutoInput& input);
// kCorruption naming what does not decode.
Result<ModelAutoInput> DecodeModelInput(const std::string& text);

// Several stores' inputs as one process's over all their scans: scans ascending, primitives by
// scan (a scan lives in one store, so each scan's primitives keep their order).
ModelAutoInput JoinModelInputs(std::vector<ModelAutoInput> inputs);

}  // namespace asbuilt
