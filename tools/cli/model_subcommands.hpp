// What the subcommands of `asbuilt model` share (tools/cli/cmd_model.cpp lists the reading and
// editing ones, tools/cli/cmd_model_make.cpp those that make features from data): the archive
// and the common options, the shape of a subcommand's entry, and applying one edit.
// Thread-safety: CLI only (one command per process).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "storage/model_store.hpp"
#include "tools/cli/common_options.hpp"

namespace asbuilt::cli {

struct Invocation;

struct ModelCli {
  std::string archive;
  const CommonOptions* common = nullptr;
  Invocation* invocation = nullptr;  // the command line, for `model auto --cluster local:N`
};
using ModelCliPtr = std::shared_ptr<ModelCli>;
using ModelAction = std::function<Status()>;

// A subcommand: it declares its options on `sub` and returns the action to run.
struct ModelSubcommand {
  const char* name;
  const char* summary;
  ModelAction (*add)(CLI::App& sub, const ModelCliPtr& cli);
};

// Builds an edit from the current model and its head (for new ids).
using MakeModelEdit = std::function<Result<ModelEdit>(const FeatureModel&, const ModelHead&)>;

// Locks the archive, builds the edit from the head, applies it (one version), prints it: one
// line, or with `json` the version and every feature it added or replaced (cmd_model.cpp).
Status ApplyModelEditFromCli(const ModelCli& cli, bool json, const MakeModelEdit& make);

// The subcommands that make features from data: auto, from-fit, connect, resize
// (cmd_model_make.cpp).
std::span<const ModelSubcommand> ModelMakeSubcommands();

}  // namespace asbuilt::cli
