// The studio's routes that look at scans: the server and its scans, pyramid tiles, images and
// perspective views (byte for byte the CLI's), picks and the points of a box. Each is one call of
// engine/api or engine/imaging; see README.md's API table for what each equals.
// Thread-safety: as StudioApi::Handle (the state's caches lock).
#pragma once

#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

ApiAnswer ServerInfo(State& s, const ApiRequest& r);  // GET /api/server
ApiAnswer Scans(State& s, const ApiRequest& r);       // GET /api/scans
ApiAnswer Tile(State& s, const ApiRequest& r);        // GET /api/tiles/SCAN/KIND/Z/X/Y.png
ApiAnswer Image(State& s, const ApiRequest& r);       // GET /api/image
ApiAnswer View(State& s, const ApiRequest& r);        // GET /api/view
ApiAnswer PickPoint(State& s, const ApiRequest& r);   // GET /api/pick
ApiAnswer Points(State& s, const ApiRequest& r);      // GET /api/points

}  // namespace asbuilt::studio
