// Internal to asbuilt_model_solids: the STEP writer behind ExportModel (model_step.cpp), in plain
// types. Thread-safety: serialised by a process-wide mutex (OCCT's translation parameters).
#pragma once

#include <string>
#include <vector>

#include "algorithms/model/solids/solid.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// The component name of a feature: its name, or "<type> <id>" when it has none.
std::string ComponentName(const Feature& feature);

// Writes the assembly `model_name` of `features` (solids[i] is features[i]'s solid) to `path`.
Status WriteStepAssembly(const std::vector<const Feature*>& features,
                         const std::vector<Solid>& solids, const std::string& model_name,
                         const std::string& path);

}  // namespace asbuilt
