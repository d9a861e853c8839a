// CLI options generated from declared parameters (tools/cli/parameter_options.hpp): a visitor
// declared only here — one file's entry and a one-line table — gets its command, its options
// with their defaults and ranges, their checks, and runs with the values given; and every
// declaration of the algorithms' visitor and job tables is well formed.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <set>

#include "algorithms/jobs/job_table.hpp"
#include "algorithms/visitor_table.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/visit/tile_context.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/cli/visitor_command.hpp"

namespace asbuilt {
namespace {

// ---- a visitor that exists only in this test: its class, declaration and entry

// Writes layer `stamp`: channel "value" = offset (mode set) or offset + times · intensity
// (mode add) per point.
class Stamp final : public Visitor {
 public:
  Stamp(double offset, long times, bool add) : offset_(offset), times_(times), add_(add) {}
  std::string name() const override { return "stamp"; }
  std::string parameters() const override {
    return "offset=" + std::to_string(offset_) + " times=" + std::to_string(times_) +
           " mode=" + (add_ ? "add" : "set");
  }
  std::string output() const override { return "stamp"; }
  int halo() const override { return 0; }
  Status Visit(TileContext& context) const override {
    const PointTile& points = context.points();
    std::vector<float> values(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      values[i] = static_cast<float>(offset_ +
                                     (add_ ? double(times_) * points.intensity[i] / 65535.0 : 0.0));
    context.output().channels.push_back({"value", 1, std::move(values)});
    return Status::Ok();
  }

 private:
  double offset_;
  long times_;
  bool add_;
};

constexpr ParameterSpec kStampParameters[] = {
    {.name = "offset",
     .type = ParameterType::kNumber,
     .default_text = "0",
     .help = "Added to every value",
     .min = -10,
     .max = 10},
    {.name = "times",
     .type = ParameterType::kInteger,
     .default_text = "1",
     .help = "Factor of the intensity",
     .min = 1,
     .max = 5},
    {.name = "mode",
     .type = ParameterType::kChoice,
     .default_text = "add",
     .help = "add the intensity, or set the offset alone",
     .choices = "add|set"},
    {.name = "dry_run", .type = ParameterType::kFlag, .default_text = "false", .help = "Refuse"},
};

Result<std::unique_ptr<Visitor>> MakeStamp(const ParameterValues& values) {
  if (values.Flag("dry_run")) return Status::InvalidArgument("parameter dry_run: refused");
  return std::unique_ptr<Visitor>(
      new Stamp(values.Number("offset"), values.Integer("times"), values.Choice("mode") == "add"));
}

constexpr VisitorEntry kStampEntry{"stamp", "writes layer `stamp` from the intensity",
                                   kStampParameters, MakeStamp};

// ---- the tests

class GeneratedOptions : public ::testing::Test {
 protected:
  GeneratedOptions() {
    app_.require_subcommand(1);
    // The table: one line per visitor.
    static const VisitorEntry kTable[] = {kStampEntry};
    cli::AddVisitorCommands(app_, invocation_, kTable);
  }
  // Parses `args` (after the program name) as main does.
  void Parse(std::vector<std::string> args) {
    args.insert(args.begin(), "asbuilt");
    std::vector<const char*> argv;
    for (const std::string& arg : args)
      argv.push_back(arg.c_str());
    app_.parse(static_cast<int>(argv.size()), argv.data());
  }
  // The message of the usage error parsing `args` raises.
  std::string Refusal(std::vector<std::string> args) {
    try {
      Parse(std::move(args));
    } catch (const CLI::ParseError& e) {
      return e.what();
    }
    ADD_FAILURE() << "parsed";
    return "";
  }
  // An archive of one 40 × 30 PTX scan.
  std::string Archive() {
    testing::WritePtxFile(dir_.Sub("s.ptx"), {testing::PtxScanSpec{}});
    IngestOptions ingest;
    ingest.archive = dir_.Sub("a");
    ingest.files = {dir_.Sub("s.ptx")};
    ingest.tile_size = 16;
    ingest.progress = ProgressMode::kNone;
    EXPECT_TRUE(Ingest(ingest, nullptr).ok());
    return dir_.Sub("a");
  }
  // Every value of layer `stamp`, and the matching intensities, of scan 0.
  void ReadStamp(const std::string& archive, std::vector<float>& values,
                 std::vector<double>& intensities) {
    StoreOptions read_only;
    read_only.read_only = true;
    auto store = OpenArchive(archive, read_only).value();
    const ScanInfo scan = ReadScans(*store).value().at(0);
    auto reader = ScanReader::Open(*store, scan, {}).value();
    const LayerInfo layer = reader->RequireLayer("stamp", LayerKind::kValues).value();
    for (std::uint16_t row = 0; row < reader->grid().tile_rows(); ++row)
      for (std::uint16_t col = 0; col < reader->grid().tile_cols(); ++col) {
        const auto points = reader->ReadPoints({row, col}).value();
        if (!points) continue;
        const LayerTile tile =
            reader->ReadValues(layer, {row, col}, static_cast<std::uint32_t>(points->size()))
                .value();
        const auto& v = std::get<std::vector<float>>(tile.channels.at(0).values);
        values.insert(values.end(), v.begin(), v.end());
        for (std::uint16_t i : points->intensity)
          intensities.push_back(i / 65535.0);
      }
  }

  CLI::App app_{"test"};
  cli::Invocation invocation_;
  testing::TempDir dir_;
};

TEST_F(GeneratedOptions, TheDeclarationGivesTheCommandItsOptionsDefaultsAndRanges) {
  CLI::App* stamp = app_.get_subcommand("stamp");
  ASSERT_NE(stamp, nullptr);
  EXPECT_NE(stamp->get_description().find("Writes layer `stamp`"), std::string::npos);
  for (const char* name : {"--offset", "--times", "--mode", "--dry-run", "--scan", "--threads"})
    EXPECT_NE(stamp->get_option_no_throw(name), nullptr) << name;
  EXPECT_EQ(stamp->get_option("--offset")->get_default_str(), "0");
  EXPECT_EQ(stamp->get_option("--mode")->get_default_str(), "add");
  const std::string help = stamp->help();
  for (const char* text : {"Added to every value", "a number in [-10, 10]", "an integer in [1, 5]",
                           "one of add, set", "Refuse"})
    EXPECT_NE(help.find(text), std::string::npos) << text << " not in\n" << help;
}

TEST_F(GeneratedOptions, BadValuesAreUsageErrorsNamingTheOptionAndWhatItAccepts) {
  EXPECT_EQ(Refusal({"stamp", "a", "--offset", "11"}),
            "--offset: '11' is not a number in [-10, 10]");
  EXPECT_EQ(Refusal({"stamp", "a", "--times", "2.5"}),
            "--times: '2.5' is not an integer in [1, 5]");
  EXPECT_EQ(Refusal({"stamp", "a", "--mode", "sub"}), "--mode: 'sub' is not one of add, set");
}

TEST_F(GeneratedOptions, TheCommandRunsTheVisitorWithTheValuesGiven) {
  const std::string archive = Archive();
  Parse({"stamp", archive, "--offset", "2.5", "--times", "3", "-q"});
  ASSERT_TRUE(invocation_.run);
  const Status ran = invocation_.run();
  ASSERT_TRUE(ran.ok()) << ran.ToString();
  std::vector<float> values;
  std::vector<double> intensities;
  ReadStamp(archive, values, intensities);
  ASSERT_GT(values.size(), 900u);
  ASSERT_EQ(values.size(), intensities.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    ASSERT_NEAR(values[i], 2.5 + 3 * intensities[i], 1e-6);
  // The factory's own refusal comes back as a usage error (exit 1) naming the visitor.
  Parse({"stamp", archive, "--dry-run", "-q"});
  const Status refused = invocation_.run();
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.message(), "visitor stamp: parameter dry_run: refused");
}

// What every declaration of a table must satisfy: unique snake_case names, help, a default that
// is a value of its own declaration (or none), a range, choices.
void ExpectWellFormed(std::string_view owner, std::span<const ParameterSpec> specs) {
  std::set<std::string_view> names;
  for (const ParameterSpec& spec : specs) {
    SCOPED_TRACE(std::string(owner) + " " + std::string(spec.name));
    EXPECT_TRUE(names.insert(spec.name).second);
    for (char c : spec.name)
      EXPECT_TRUE(std::islower(static_cast<unsigned char>(c)) || c == '_');
    EXPECT_FALSE(spec.help.empty());
    if (!spec.default_text.empty()) {
      EXPECT_TRUE(CheckParameterText(spec, spec.default_text).ok());
    }
    if (spec.type == ParameterType::kInteger || spec.type == ParameterType::kNumber) {
      EXPECT_LT(spec.min, spec.max);
      EXPECT_GE(spec.count, 1u);
    }
    if (spec.type == ParameterType::kChoice) {
      EXPECT_GE(ChoiceNames(spec).size(), 2u);
    }
  }
  EXPECT_TRUE(ParseParameters(specs, {}).ok());
}

TEST(ParameterTables, EveryVisitorAndJobDeclarationIsWellFormed) {
  std::set<std::string_view> commands;
  for (const VisitorEntry& entry : AlgorithmVisitors()) {
    ExpectWellFormed(entry.name, entry.parameters);
    EXPECT_TRUE(commands.insert(entry.name).second);
  }
  for (const JobEntry& entry : AlgorithmJobs()) {
    ExpectWellFormed(entry.name, entry.parameters);
    EXPECT_TRUE(commands.insert(entry.name).second);
  }
  EXPECT_EQ(commands, (std::set<std::string_view>{"smooth", "normals", "mesh", "mixed", "detect",
                                                  "fit", "model_auto"}));
}

TEST(ParameterTables, TheVisitorCommandsHaveEveryDeclaredParameterAsAnOption) {
  CLI::App app{"test"};
  cli::Invocation invocation;
  cli::AddAlgorithmVisitorCommands(app, invocation);
  // Today's flags, and smooth's --iterations, which had none before its declaration.
  for (const auto& [command, option] :
       std::vector<std::pair<std::string, std::string>>{{"smooth", "--estimator"},
                                                        {"smooth", "--window"},
                                                        {"smooth", "--sigma-spatial"},
                                                        {"smooth", "--iterations"},
                                                        {"normals", "--window"},
                                                        {"mesh", "--max-incidence"},
                                                        {"mesh", "--max-edge-factor"},
                                                        {"mesh", "--keep-flagged"},
                                                        {"mixed", "--min-gap"},
                                                        {"mixed", "--ratio"}})
    EXPECT_NE(app.get_subcommand(command)->get_option_no_throw(option), nullptr)
        << command << " " << option;
  EXPECT_EQ(app.get_subcommand("smooth")->get_option("--iterations")->get_default_str(), "12");
  EXPECT_EQ(app.get_subcommand("normals")->get_option("--window")->get_default_str(), "5");
}

}  // namespace
}  // namespace asbuilt
