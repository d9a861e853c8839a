#include "algorithms/model/solids/model_export.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "engine/formats/mesh_file_reader.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;

Feature Make(std::uint64_t id, FeatureGeometry geometry, std::string name,
             StandardDesignation standard = {}) {
  Feature feature;
  feature.id = id;
  feature.name = std::move(name);
  feature.geometry = std::move(geometry);
  feature.standard = std::move(standard);
  return feature;
}

// A small line: a pipe, an elbow, a flange, an unnamed tee, an H beam, and a plate with a hole (a
// Boolean consuming a box and a ball).
std::vector<Feature> SampleModel() {
  std::vector<Feature> model = {
      Make(1, PipeFeature{{0, 0, 0}, {2, 0, 0}, 0.2191, 0.00818}, "line 1 pipe 1",
           {"ASME B36.10M", "NPS 8", "STD"}),
      Make(2, ElbowFeature{{2, 0.3048, 0}, {0, 0, 1}, {0, -1, 0}, 0.3048, kPi / 2, 0.2191},
           "line 1 elbow 1", {"ASME B16.9", "NPS 8", "STD"}),
      Make(3,
           FlangeFeature{{-0.1, 0, 0},
                         {1, 0, 0},
                         FlangeKind::kWeldNeck,
                         0.3429,
                         0.0286,
                         0.2027,
                         0.2445,
                         0.0635},
           "line 1 flange", {"ASME B16.5", "NPS 8", "150"}),
      Make(4, TeeFeature{{4, 0, 0}, {5, 0, 0}, {4.5, 0, 0}, {4.5, 0.5, 0}, 0.2191, 0.1683}, ""),
      Make(5,
           SteelFeature{{0, 2, -1}, {6, 2, -1}, {0, 0, 1}, SectionKind::kH, 0.3, 0.3, 0.01, 0.015},
           "rack beam", {"JIS G 3192", "H 300x300x10x15", ""}),
      Make(6, BoxFeature{{3, 3, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.02}}, "plate blank"),
      Make(7, BallFeature{{3, 3, 0}, 0.2}, "hole"),
      Make(8, BooleanFeature{BooleanOp::kDifference, {6, 7}}, "plate with hole")};
  model[5].consumed_by = model[6].consumed_by = 8;
  return model;
}

std::vector<Solid> SolidsOf(const std::vector<Feature>& model) {
  std::vector<Solid> solids;
  for (const Feature& feature : model) {
    if (feature.consumed_by != 0) continue;
    auto solid = MakeSolid(feature, model);
    EXPECT_TRUE(solid.ok()) << solid.status().ToString();
    if (solid.ok()) solids.push_back(std::move(solid).value());
  }
  return solids;
}

std::string Attribute(const StepSolid& solid, const std::string& name) {
  for (const auto& [key, value] : solid.attributes)
    if (key == name) return value;
  return "(none)";
}

TEST(ModelExport, StepRoundTripKeepsNamesAttributesAndVolumes) {
  testing::TempDir dir;
  const std::string path = dir.Sub("plant.step");
  const auto model = SampleModel();
  auto report = ExportModel(model, path, ModelFileFormat::kStep);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->features, 8u);
  EXPECT_EQ(report->exported, 6u);
  EXPECT_EQ(report->consumed, 2u);
  EXPECT_GT(report->bytes, 1000u);
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));

  auto read = ReadStepSolids(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  const std::vector<Solid> solids = SolidsOf(model);
  ASSERT_EQ(read->size(), solids.size());
  const std::vector<std::string> names = {"line 1 pipe 1", "line 1 elbow 1", "line 1 flange",
                                          "tee 4",         "rack beam",      "plate with hole"};
  const std::vector<std::string> types = {"pipe", "elbow", "flange", "tee", "steel", "boolean"};
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const StepSolid& back = (*read)[i];
    SCOPED_TRACE(names[i]);
    EXPECT_EQ(back.name, names[i]);
    EXPECT_TRUE(back.solid.Check().ok()) << back.solid.Check().ToString();
    EXPECT_NEAR(back.solid.Volume(), solids[i].Volume(), 1e-6 * solids[i].Volume());
    EXPECT_EQ(Attribute(back, "type"), types[i]);
    const SolidBounds a = back.solid.Bounds(), b = solids[i].Bounds();
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.min[k], b.min[k], 1e-6);  // metres in, metres out
      EXPECT_NEAR(a.max[k], b.max[k], 1e-6);
    }
  }
  EXPECT_EQ(Attribute((*read)[0], "id"), "1");
  EXPECT_EQ(Attribute((*read)[0], "standard"), "ASME B36.10M");
  EXPECT_EQ(Attribute((*read)[0], "size"), "NPS 8");
  EXPECT_EQ(Attribute((*read)[0], "schedule"), "STD");
  EXPECT_EQ((*read)[0].description, "pipe; ASME B36.10M; NPS 8; STD");
  EXPECT_EQ(Attribute((*read)[4], "size"), "H 300x300x10x15");
  EXPECT_EQ(Attribute((*read)[4], "schedule"), "(none)");  // empty fields are left out
  EXPECT_EQ((*read)[3].description, "tee");

  // What any STEP reader sees: the products and the attribute entities in the file's text (its
  // lines joined: the writer wraps long records).
  std::ifstream in(path);
  std::string text, line;
  while (std::getline(in, line))
    text += line.substr(std::min(line.find_first_not_of(' '), line.size()));
  EXPECT_NE(text.find("AUTOMOTIVE_DESIGN"), std::string::npos);  // AP214
  EXPECT_NE(text.find("PRODUCT('line 1 elbow 1','line 1 elbow 1','elbow; ASME B16.9; NPS 8; STD'"),
            std::string::npos);
  EXPECT_NE(text.find("NEXT_ASSEMBLY_USAGE_OCCURRENCE('2','line 1 elbow 1'"), std::string::npos);
  EXPECT_NE(text.find("DESCRIPTIVE_REPRESENTATION_ITEM('size','NPS 8')"), std::string::npos);
  EXPECT_NE(text.find("PROPERTY_DEFINITION('user defined attributes','asbuilt feature'"),
            std::string::npos);
}

// A round bar and a square bar of one size read back as solids of their own volumes, told apart
// by the `section` attribute (their designations differ too: RB 36, SQ 36).
TEST(ModelExport, RoundAndSquareBarsReadBackWithTheirSectionKind) {
  testing::TempDir dir;
  const std::string path = dir.Sub("bars.step");
  const double d = 0.036;
  const std::vector<Feature> model = {
      Make(1, SteelFeature{{0, 0, 0}, {0, 0, 3}, {1, 0, 0}, SectionKind::kRoundBar, d, d},
           "tie rod", {"JIS G 3191", "RB 36", ""}),
      Make(2, SteelFeature{{1, 0, 0}, {1, 0, 3}, {1, 0, 0}, SectionKind::kBar, d, d}, "brace",
           {"JIS G 3191", "SQ 36", ""})};
  ASSERT_TRUE(ExportModel(model, path, ModelFileFormat::kStep).ok());
  auto read = ReadStepSolids(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 2u);
  EXPECT_TRUE((*read)[0].solid.Check().ok());
  EXPECT_NEAR((*read)[0].solid.Volume(), kPi * d * d / 4 * 3, 1e-9);
  EXPECT_NEAR((*read)[1].solid.Volume(), d * d * 3, 1e-9);
  EXPECT_EQ(Attribute((*read)[0], "section"), "round-bar");
  EXPECT_EQ(Attribute((*read)[0], "size"), "RB 36");
  EXPECT_EQ(Attribute((*read)[1], "section"), "bar");
  EXPECT_EQ((*read)[0].description, "steel; JIS G 3191; RB 36");
}

TEST(ModelExport, RepeatedNamesKeepTheirOwnAttributesAndQuotesSurvive) {
  testing::TempDir dir;
  const std::string path = dir.Sub("twins.stp");
  const std::vector<Feature> model = {
      Make(10, PipeFeature{{0, 0, 0}, {1, 0, 0}, 0.1, 0}, "pipe", {"", "NPS 4", ""}),
      Make(11, PipeFeature{{0, 1, 0}, {3, 1, 0}, 0.2, 0}, "pipe", {"", "NPS 8", ""}),
      Make(12, BallFeature{{5, 0, 0}, 0.1}, "operator's \\ 'float' ball", {"", "DN 200", ""})};
  ASSERT_TRUE(ExportModel(model, path, ModelFileFormat::kStep).ok());
  auto read = ReadStepSolids(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->size(), 3u);
  // Quotes and backslashes survive the STEP string encoding.
  EXPECT_EQ(read->back().name, "operator's \\ 'float' ball");
  EXPECT_EQ(Attribute(read->back(), "size"), "DN 200");
  read->pop_back();
  for (const StepSolid& solid : *read) {
    const bool small = Attribute(solid, "id") == "10";
    EXPECT_EQ(Attribute(solid, "size"), small ? "NPS 4" : "NPS 8");
    EXPECT_NEAR(solid.solid.Volume(), small ? kPi * 0.0025 : kPi * 0.01 * 3, 1e-9);
  }
}

// A mesh file read back (engine/formats/mesh_file_reader.hpp), welded where STL repeats corners.
TriangleMesh ReadMesh(const std::string& path) {
  auto file = ReadMeshFile(path);
  EXPECT_TRUE(file.ok()) << file.status().ToString();
  TriangleMesh mesh;
  if (!file.ok()) return mesh;
  mesh.vertices = file->vertices;
  mesh.triangles = file->triangles;
  return mesh;
}

TEST(ModelExport, MeshFilesAreClosedWithTheSolidsVolume) {
  testing::TempDir dir;
  const auto model = SampleModel();
  double volume = 0, area = 0;
  for (const Solid& solid : SolidsOf(model)) {
    volume += solid.Volume();
    area += solid.SurfaceArea();
  }
  ModelExportOptions options;
  options.chordal_tolerance = 0.0005;
  for (const char* name : {"plant.stl", "plant.obj", "plant.off", "plant.ply"}) {
    SCOPED_TRACE(name);
    const std::string path = dir.Sub(name);
    auto format = ParseModelFileFormat(path);
    ASSERT_TRUE(format.ok());
    auto report = ExportModel(model, path, *format, options);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    EXPECT_EQ(report->exported, 6u);
    EXPECT_NEAR(report->volume, volume, 1e-12);
    const TriangleMesh mesh = ReadMesh(path);
    EXPECT_EQ(mesh.triangles.size(), report->triangles);
    EXPECT_EQ(CountUnpairedEdges(mesh), 0u);
    // Text formats round to micrometres and STL to float32: a little beyond the chordal error.
    EXPECT_NEAR(SignedVolume(mesh), volume, area * (options.chordal_tolerance + 1e-5));
  }
}

TEST(ModelExport, FailuresAreErrorsAndLeaveNoFile) {
  testing::TempDir dir;
  auto model = SampleModel();
  std::get<ElbowFeature>(model[1].geometry).angle = 4;  // beyond π
  for (const char* name : {"bad.step", "bad.ply"}) {
    const std::string path = dir.Sub(name);
    auto report = ExportModel(model, path, *ParseModelFileFormat(path));
    ASSERT_FALSE(report.ok());
    EXPECT_EQ(report.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(report.status().message().find(name), std::string::npos);
    EXPECT_NE(report.status().message().find("feature 2 'line 1 elbow 1' (elbow): angle"),
              std::string::npos)
        << report.status().ToString();
    EXPECT_FALSE(std::filesystem::exists(path));
  }
  // Nothing of its own to export.
  std::vector<Feature> consumed = {SampleModel()[5]};
  EXPECT_EQ(ExportModel(consumed, dir.Sub("none.step"), ModelFileFormat::kStep).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ExportModel(SampleModel(), "-", ModelFileFormat::kStep).status().code(),
            StatusCode::kInvalidArgument);
  // Two features with one id.
  std::vector<Feature> twins = {SampleModel()[0], SampleModel()[0]};
  EXPECT_FALSE(ExportModel(twins, dir.Sub("twins.step"), ModelFileFormat::kStep).ok());

  EXPECT_EQ(ReadStepSolids(dir.Sub("missing.step")).status().code(), StatusCode::kNotFound);
  const std::string garbage = dir.Sub("garbage.step");
  std::ofstream(garbage) << "this is not ISO-10303-21\n";
  EXPECT_EQ(ReadStepSolids(garbage).status().code(), StatusCode::kBadInput);
}

TEST(ModelExport, FormatsFromNamesAndExtensions) {
  EXPECT_EQ(*ParseModelFileFormat("plant.step"), ModelFileFormat::kStep);
  EXPECT_EQ(*ParseModelFileFormat("PLANT.stp"), ModelFileFormat::kStep);
  EXPECT_EQ(*ParseModelFileFormat("stl"), ModelFileFormat::kStl);
  EXPECT_EQ(*ParseModelFileFormat("a.b/plant.obj"), ModelFileFormat::kObj);
  EXPECT_EQ(*ParseModelFileFormat("off"), ModelFileFormat::kOff);
  EXPECT_EQ(*ParseModelFileFormat("x.ply"), ModelFileFormat::kPly);
  EXPECT_EQ(ParseModelFileFormat("plant.iges").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
