// The feature model's calls: a server started without ModelFunctions answers them
// `unsupported` (and edits still need a writer), and MeshModel (engine/api/model_calls.hpp)
// picks the features asked for, names a missing one, checks the tolerance and stops at the
// answer limit — with functions of the test's own, as the engine may not use algorithms'.
#include <gtest/gtest.h>

#include <csignal>

#include "engine/api/client.hpp"
#include "engine/api/model_calls.hpp"
#include "storage/archive_meta.hpp"
#include "tests/engine/api/api_fixture.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

constexpr const char* kToken = "0123456789abcdef-test-token";

template <typename F>
client::ErrorCode CodeOf(F&& call) {
  try {
    call();
  } catch (const client::Error& e) {
    return e.code();
  }
  ADD_FAILURE() << "the call succeeded";
  return client::ErrorCode::kFailed;
}

TEST(ApiModelCalls, AServerWithoutModelFunctionsAnswersUnsupported) {
  TempDir dir;
  testing::BuildTestArchive(dir.Sub("a"));
  {
    auto server = testing::StartTestServer(dir.Sub("a"), {}, dir.Sub("server.err"));
    client::Client c(server->address());
    EXPECT_EQ(CodeOf([&] { c.Model(); }), client::ErrorCode::kUnsupported);
    EXPECT_EQ(CodeOf([&] { c.ModelHistory(); }), client::ErrorCode::kUnsupported);
    EXPECT_EQ(CodeOf([&] { c.ModelMesh({}); }), client::ErrorCode::kUnsupported);
    EXPECT_EQ(CodeOf([&] { c.EditModel("{}", ""); }), client::ErrorCode::kPermissionDenied);
    EXPECT_EQ(CodeOf([&] { c.UndoModel(""); }), client::ErrorCode::kPermissionDenied);
    EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  }
  auto server = testing::StartTestServer(dir.Sub("a"), {"--writable", "--token", kToken},
                                         dir.Sub("server.err"));
  client::Client c(server->address());
  EXPECT_EQ(CodeOf([&] { c.EditModel("{}", "wrong"); }), client::ErrorCode::kPermissionDenied);
  EXPECT_EQ(CodeOf([&] { c.EditModel("{}", kToken); }), client::ErrorCode::kUnsupported);
  EXPECT_EQ(CodeOf([&] { c.RedoModel(kToken); }), client::ErrorCode::kUnsupported);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST(ApiModelCalls, MeshModelPicksTheFeaturesAndStopsAtTheAnswerLimit) {
  TempDir dir;
  auto store = OpenArchive(dir.Sub("a"), {.create = true, .initial_map_bytes = 1u << 20});
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  ModelEdit edit;
  edit.description = "two balls";
  for (std::uint64_t id : {1, 2}) {
    Feature f;
    f.id = id;
    f.geometry = BallFeature{{static_cast<double>(id), 0, 0}, 0.25};
    edit.added.push_back(f);
  }
  ASSERT_TRUE(ApplyModelEdit(**store, edit).ok());
  api::ModelFunctions functions;
  std::vector<double> tolerances;
  functions.mesh = [&tolerances](const Feature& f, std::span<const Feature> model,
                                 double tolerance) -> Result<api::FeatureMeshData> {
    tolerances.push_back(tolerance);
    api::FeatureMeshData mesh;
    mesh.vertices.assign(3000, static_cast<float>(f.id));
    mesh.triangles.assign(3000, 0);
    mesh.solid_volume = static_cast<double>(model.size());
    return mesh;
  };
  bool too_large = false;
  auto all = api::MeshModel(**store, functions, std::nullopt, {}, 0.002, 1 << 20, &too_large);
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  EXPECT_EQ(all->version, 1u);
  ASSERT_EQ(all->meshes.size(), 2u);
  EXPECT_EQ(all->meshes[1].id, 2u);
  EXPECT_EQ(all->meshes[1].vertices[0], 2.0f);
  EXPECT_EQ(all->meshes[0].solid_volume, 2.0);  // the whole model was passed in
  EXPECT_EQ(tolerances, (std::vector<double>{0.002, 0.002}));
  auto one = api::MeshModel(**store, functions, std::nullopt, {2}, 0.002, 1 << 20, &too_large);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->meshes.size(), 1u);
  EXPECT_EQ(one->meshes[0].id, 2u);
  // Version 0 is the empty model.
  auto empty = api::MeshModel(**store, functions, 0, {}, 0.002, 1 << 20, &too_large);
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->meshes.empty());
  auto missing = api::MeshModel(**store, functions, std::nullopt, {7}, 0.002, 1 << 20, &too_large);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("feature 7"), std::string::npos);
  auto zero = api::MeshModel(**store, functions, std::nullopt, {}, 0, 1 << 20, &too_large);
  EXPECT_EQ(zero.status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(too_large);
  // Each mesh takes 24 KB: two are over a 40 000-byte answer.
  auto over = api::MeshModel(**store, functions, std::nullopt, {}, 0.002, 40000, &too_large);
  EXPECT_EQ(over.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(too_large);
}

}  // namespace
}  // namespace asbuilt
