// The studio's routes that edit the feature model, each a POST whose JSON body carries what the
// `asbuilt model` subcommand of the same name takes, built by the function that subcommand calls
// (tools/cli/model_make.hpp, algorithms/model/feature_edit.hpp) and applied through ApplyEdit
// (one version each, the archive lock), so undo takes each back: from-fit (a pipe from a
// cylinder, a flange from a plane and three rim points, a prism traced on a plane with
// right-angle snapping, a steel member on the plane of a face), connect (elbow, tee or
// reducer), copy, move, rotate, resize, delete, and undo/redo.
// Thread-safety: as StudioApi::Handle (edits serialise in ApplyEdit's archive lock).
#pragma once

#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

ApiAnswer FromFit(State& s, const ApiRequest& r);  // POST /api/model/from-fit
ApiAnswer Connect(State& s, const ApiRequest& r);  // POST /api/model/connect
ApiAnswer Copy(State& s, const ApiRequest& r);     // POST /api/model/copy
ApiAnswer Move(State& s, const ApiRequest& r);     // POST /api/model/move
ApiAnswer Rotate(State& s, const ApiRequest& r);   // POST /api/model/rotate
ApiAnswer Resize(State& s, const ApiRequest& r);   // POST /api/model/resize
ApiAnswer Delete(State& s, const ApiRequest& r);   // POST /api/model/delete
ApiAnswer UndoRedo(State& s, bool undo);           // POST /api/model/undo, /redo

}  // namespace asbuilt::studio
