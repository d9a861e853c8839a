// The studio's routes that read the feature model: the model and its history,
// its outlines (over the image and in the world) and the STEP export — each through the function
// the CLI's `model list|history`, `image --model` and `export-model` call.
// Thread-safety: as StudioApi::Handle.
#pragma once

#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

ApiAnswer Model(State& s, const ApiRequest& r);       // GET /api/model
ApiAnswer History(State& s, const ApiRequest& r);     // GET /api/model/history
ApiAnswer Outlines(State& s, const ApiRequest& r);    // GET /api/model/outlines
ApiAnswer Lines(State& s, const ApiRequest& r);       // GET /api/model/lines
ApiAnswer ExportStep(State& s, const ApiRequest& r);  // GET /api/model/export.step

}  // namespace asbuilt::studio
