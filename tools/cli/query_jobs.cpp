#include "tools/cli/query_jobs.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "engine/api/access.hpp"
#include "engine/formats/output_file.hpp"
#include "engine/jobs/parameters.hpp"
#include "engine/run/progress.hpp"

namespace asbuilt::cli {
namespace {

struct RunCliOptions {
  std::string name, scan, token_file, output;
  std::vector<std::string> parameters;
};

// "  window: an integer in [3, 65], default 7 — Window of K x K grid cells (odd)", the line of
// the listing, worded by the declaration's own description.
std::string ParameterLine(const client::ParameterInfo& p) {
  std::string choices;
  for (const std::string& choice : p.choices)
    choices += (choices.empty() ? "" : "|") + choice;
  ParameterSpec spec;
  spec.name = p.name;
  spec.type = static_cast<ParameterType>(static_cast<int>(p.type));
  spec.min = p.min;
  spec.max = p.max;
  spec.choices = choices;
  spec.count = p.count;
  std::string line = "  " + p.name + ": " + DescribeAccepted(spec);
  line += p.default_value.empty() ? ", optional" : ", default " + p.default_value;
  return line + " — " + p.help + "\n";
}

// Progress of the job's scans as bars on stderr, one per scan.
class RemoteProgress {
 public:
  RemoteProgress(std::string task, ProgressMode mode) : task_(std::move(task)), mode_(mode) {}
  ~RemoteProgress() { Finish(); }
  // Ends the bar of the last scan (before the report prints).
  void Finish() {
    if (progress_) progress_->Finish();
    progress_.reset();
  }
  void Update(const client::JobProgress& p) {
    if (p.scan != current_) {
      Finish();
      progress_ = std::make_unique<ProgressReporter>(task_ + " scan " + std::to_string(p.scan),
                                                     p.tiles_total, "tiles", mode_);
      current_ = p.scan;
      reported_ = 0;
    }
    progress_->SetTotal(p.tiles_total);
    if (p.tiles_done > reported_) progress_->Advance(p.tiles_done - reported_);
    reported_ = p.tiles_done;
  }

 private:
  std::string task_;
  ProgressMode mode_;
  std::unique_ptr<ProgressReporter> progress_;
  std::uint32_t current_ = ~0u;
  std::uint64_t reported_ = 0;
};

Result<std::vector<std::pair<std::string, std::string>>> ParameterPairs(
    const std::vector<std::string>& given) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const std::string& parameter : given) {
    const std::size_t equals = parameter.find('=');
    if (equals == std::string::npos || equals == 0)
      return Status::InvalidArgument("--param '" + parameter + "' is not KEY=VALUE");
    pairs.emplace_back(parameter.substr(0, equals), parameter.substr(equals + 1));
  }
  return pairs;
}

// The job of the server's table called `name`, if any (a server without jobs has none).
std::optional<client::JobInfo> FindServerJob(client::Client& server, const std::string& name) {
  std::vector<client::JobInfo> jobs;
  try {
    jobs = server.Jobs();
  } catch (const client::Error& error) {
    if (error.code() != client::ErrorCode::kUnimplemented) throw;
  }
  for (const client::JobInfo& job : jobs)
    if (job.name == name) return job;
  return std::nullopt;
}

Status PrintJobReport(const RunCliOptions& o, const CommonOptions& common,
                      const client::JobReport& report) {
  if (!common.quiet) std::fputs(report.summary.c_str(), o.output == "-" ? stderr : stdout);
  if (o.output.empty()) return Status::Ok();
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(o.output));
  ASBUILT_RETURN_IF_ERROR(out->Write(nlohmann::json::parse(report.json).dump(1) + "\n"));
  return out->Commit();
}

Status RunNamed(const RunCliOptions& o, const CommonOptions& common, client::Client& server) {
  ASBUILT_ASSIGN_OR_RETURN(auto parameters, ParameterPairs(o.parameters));
  std::string token;
  if (!o.token_file.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(token, api::ReadTokenFile(o.token_file));
  }
  RemoteProgress progress(o.name, common.progress);
  const auto update = [&progress](const client::JobProgress& p) { progress.Update(p); };
  if (const auto job = FindServerJob(server, o.name)) {
    const client::JobQuery query{o.name, o.scan, std::move(parameters)};
    const client::JobReport report =
        job->writes ? server.RunJobAsWriter(query, token, update) : server.RunJob(query, update);
    progress.Finish();
    return PrintJobReport(o, common, report);
  }
  const auto reports = server.RunVisitor({o.name, o.scan, std::move(parameters)}, token, update);
  progress.Finish();
  if (common.quiet) return Status::Ok();
  for (const client::VisitorScanReport& r : reports)
    std::printf(
        "scan %u %s: %s -> layer %s: %llu tiles (%llu done before%s), %llu points in "
        "%.2f s\n",
        r.scan, r.name.c_str(), o.name.c_str(), r.output_layer.c_str(),
        static_cast<unsigned long long>(r.tiles),
        static_cast<unsigned long long>(r.tiles_done_before), r.restarted ? ", started over" : "",
        static_cast<unsigned long long>(r.points_visited), r.seconds);
  return Status::Ok();
}

CLI::App* Call(CLI::App& query, const char* name, const char* summary,
               const std::shared_ptr<QueryCall>& action, QueryCall call) {
  CLI::App* sub = query.add_subcommand(name, summary);
  sub->fallthrough();  // the common options may follow the call
  sub->parse_complete_callback([action, call = std::move(call)] { *action = call; });
  return sub;
}

}  // namespace

void AddQueryJobCalls(CLI::App& query, const Invocation& invocation,
                      const std::shared_ptr<QueryCall>& action) {
  Call(query, "visitors", "The visitors a writable server can run, with their parameters", action,
       [](client::Client& server) -> Status {
         for (const client::VisitorInfo& v : server.Visitors()) {
           std::printf("%-10s %s\n", v.name.c_str(), v.description.c_str());
           for (const client::ParameterInfo& p : v.parameters)
             std::fputs(ParameterLine(p).c_str(), stdout);
         }
         return Status::Ok();
       });
  Call(query, "jobs", "The jobs the server can run, with their parameters", action,
       [](client::Client& server) -> Status {
         for (const client::JobInfo& j : server.Jobs()) {
           std::printf("%-10s %s%s\n", j.name.c_str(), j.description.c_str(),
                       j.writes ? " (writes: a writable server and its token)" : "");
           for (const client::ParameterInfo& p : j.parameters)
             std::fputs(ParameterLine(p).c_str(), stdout);
         }
         return Status::Ok();
       });
  auto options = std::make_shared<RunCliOptions>();
  const CommonOptions& common = invocation.common;
  CLI::App* run = Call(
      query, "run", "Run a visitor or a job on the server, with progress", action,
      [options, &common](client::Client& server) { return RunNamed(*options, common, server); });
  run->add_option("name", options->name, "A visitor (see visitors) or a job (see jobs)")
      ->required();
  run->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  run->add_option("--param", options->parameters, "KEY=VALUE parameter (repeat), e.g. window=7");
  run->add_option("--token-file", options->token_file, "The server's token");
  run->add_option("-o,--output", options->output,
                  "A job's result document (JSON): a file, or - for stdout");
}

}  // namespace asbuilt::cli
