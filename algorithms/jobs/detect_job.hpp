// The `detect` job: automatic detection of base surfaces over whole scans (algorithms/detect.hpp),
// as `asbuilt detect` and the query API's `run detect` run it.
//
// Owns: the detect job's declared parameters (tolerance, angle, min_points, planes_only, and
// standard and snap_tolerance as `fit` declares them, algorithms/jobs/snap_report.hpp) and its
// table entry, and the run over the chosen scans: per scan the tiles read through SurfaceTiles
// (half of the memory budget), detection with progress and cancel (a quarter for the label
// maps), then the `labels` layer written (algorithms/labels_layer.hpp), and the result — the
// primitives table ("asbuilt-primitives" version 1: per scan its pose, statistics and
// primitives with type, parameters in the scanner frame, RMS, points, boxes, axial extent and
// pieces; with a standard, per cylinder the size taken and its deviation, or the nearest size
// and how far it is) and one summary line per scan; and the one table of several stores' runs. The
// job writes: it runs under the archive lock. A cancelled scan leaves its old labels layer
// untouched (cancel is checked until the layer is written); scans finished before stay written. A
// rerun detects from scratch. Thread-safety: the entry is immutable; a run is one call on one
// thread.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "algorithms/detect.hpp"
#include "engine/jobs/job.hpp"

namespace asbuilt {

const JobEntry& DetectJobEntry();

// Detection of scan `index` of `scans` as the detect job runs it — progress ("detect scan ID"),
// cancel, half the memory budget caching tiles and a quarter the label maps — and its labels
// layer written (with the job record of `detect`'s parameters), for jobs built on detection
// (`model auto`). kCancelled leaves the scan's old labels layer untouched.
// REQUIRES: context.store is writable and the caller holds the archive lock (RunJob's).
Result<DetectResult> DetectAndLabelScan(const JobContext& context, const DetectOptions& detect,
                                        const ScanInfo& scan, std::size_t index, std::size_t scans);
// Ok when every scan of `scans` has a complete `normals` layer (detection reads it); else
// kNotFound naming the scans without, so a job over several scans refuses before detecting any.
Status RequireNormals(const JobContext& context, const std::vector<ScanInfo>& scans);
// The canonical text of detection parameters, as the labels layer's job record holds it.
std::string DetectParametersText(const DetectOptions& detect);

// One primitives table of the detect job's results over several stores of an archive (its
// shards, issue 24): the first table's header with every table's scans, by scan id — the table
// one run over all the scans returns. kBadInput when a table does not parse or their headers
// (format, version, parameters) differ.
Result<std::string> MergePrimitiveTables(const std::vector<std::string>& tables);

}  // namespace asbuilt
