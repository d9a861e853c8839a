// `asbuilt model ARCHIVE auto` over an archive of several stores (issue 24): with `--cluster
// SPEC` across MPI workers, or in one process over an archive whose shards are not merged yet.
// Each store's scans are detected by the worker that writes the store (the plan of
// engine/archive/sharded_job.hpp, the labels layer's id decided over every store), through the
// job's per-store half (algorithms/jobs/model_auto_job.hpp); each store's primitives go to rank
// 0 as text (algorithms/jobs/model_input_codec.hpp), which joins them as one process would —
// scan by scan in id order — reads the points the searches ask for across the stores
// (the federation), and writes the model into the base once.
// Owns: that glue and what the command prints (the job's JSON on stdout, its summary and the
// cluster's closing line on stderr).
// Thread-safety: main thread only.
#pragma once

#include <string>

#include "engine/jobs/job.hpp"
#include "tools/cli/command.hpp"

namespace asbuilt::cli {

struct ModelAutoRun {
  std::string archive, scan, cluster;  // cluster: "" for one process over the shards
  ParameterTexts texts;
  JobOptions options;
  bool json = false, quiet = false;
};

Status RunModelAutoAcrossStores(const ModelAutoRun& run, Invocation& invocation);

}  // namespace asbuilt::cli
