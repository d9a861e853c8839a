// The edits that make features from data (seed 000 §5.3.2) as plain functions over a model and
// its head: a feature from a fitted or detected surface (`asbuilt model from-fit`) and the fitting
// that joins two pipes (`model connect`), and resizing (`model resize`). The CLI
// (cmd_model_make.cpp) and the browser studio (tools/studio/) both build their edits here, so the
// page makes exactly the feature the command makes; applying an edit (lock, one version) is the
// caller's.
//
// Owns: reading a surface document (`detect -o`'s primitives table or `fit --json`'s surface),
// the from-fit construction by `as` kind (pipe, cylinder, arch, flange, prism, steel), choosing
// elbow/tee/reducer, resizing to standard sizes, and recomputing the connections of the features an
// edit changes. Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "algorithms/primitive.hpp"
#include "storage/archive_meta.hpp"
#include "storage/model_store.hpp"

namespace asbuilt::cli {

// What `model from-fit` takes besides the surface document (its options, as text where the CLI
// takes text, so messages name the option).
struct FromFitRequest {
  std::string as = "pipe", name, kind = "slip-on";
  std::string section, face = "flange";  // steel: the catalogue section, the face fitted
  std::optional<std::uint32_t> primitive, scan;
  std::vector<std::string> rim, trace;  // "x,y,z" (world)
  double thickness = 0, hub_diameter = 0, hub_length = 0, snap_degrees = 5, sweep_degrees = 180;
};

// A surface of a detection (scans → primitives by id, with axial extents) or of a fit (one
// surface at the top level), in its scan's frame.
struct FitSurface {
  Primitive surface;
  std::uint32_t scan = 0, label = 0;
  std::optional<std::pair<double, double>> extent;
  std::uint64_t points = 0;
};

// The surface `request` chooses in `json`; `source` names the document in errors (a path).
// kBadInput for a document that is not JSON or lacks the primitive; kInvalidArgument for a
// detection without --primitive.
Result<FitSurface> ReadFitSurface(std::string_view json, const std::string& source,
                                  const FromFitRequest& request);

// The edit that adds the feature `request.as` makes of `surface`, moved by its scan's pose (from
// `scans`) into the world, with the next id of `head` and its connections to the model.
Result<ModelEdit> FromFitEdit(const FeatureModel& model, const ModelHead& head,
                              std::span<const ScanInfo> scans, const FitSurface& surface,
                              const FromFitRequest& request, const std::string& source);

// The edit that joins pipes `a` and `b` by the fitting their geometry calls for (elbow, tee or
// reducer), trimming them to its ports. kInvalidArgument naming why each kind cannot be made.
Result<ModelEdit> ConnectEdit(const FeatureModel& model, const ModelHead& head, std::uint64_t a,
                              std::uint64_t b, bool short_radius);

// The edit that resizes pipes, elbows and flanges `ids` by `step` standard sizes (`model resize`:
// +1 the next size up, -1 down; an elbow keeps its radius class, a flange its rating).
// kInvalidArgument for step 0, an unknown id, a feature of another type, a size past the table.
Result<ModelEdit> ResizeEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids,
                             int step);

// "pipe NPS 8 #3": a feature's type, size and id, the default name of a made feature.
std::string FeatureLabel(const Feature& f);

}  // namespace asbuilt::cli
