// The studio's routes of the feature model: the seeded fit, the model and its history, its
// outlines (over the image and in the world), the STEP export, the edits from-fit, connect and
// copy, and undo/redo — each through the function the CLI's `fit` and `model` commands call.
// Thread-safety: as StudioApi::Handle (edits serialise in ApplyEdit's archive lock).
#pragma once

#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

ApiAnswer Fit(State& s, const ApiRequest& r);         // GET /api/fit
ApiAnswer Model(State& s, const ApiRequest& r);       // GET /api/model
ApiAnswer History(State& s, const ApiRequest& r);     // GET /api/model/history
ApiAnswer Outlines(State& s, const ApiRequest& r);    // GET /api/model/outlines
ApiAnswer Lines(State& s, const ApiRequest& r);       // GET /api/model/lines
ApiAnswer ExportStep(State& s, const ApiRequest& r);  // GET /api/model/export.step
ApiAnswer FromFit(State& s, const ApiRequest& r);     // POST /api/model/from-fit
ApiAnswer Connect(State& s, const ApiRequest& r);     // POST /api/model/connect
ApiAnswer Copy(State& s, const ApiRequest& r);        // POST /api/model/copy
ApiAnswer UndoRedo(State& s, bool undo);              // POST /api/model/undo, /redo

}  // namespace asbuilt::studio
