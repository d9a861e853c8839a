// The query API serves a scan's attributes: its scan info lists them with their types and the
// `attributes` layer's tiles come through with every channel, typed as stored (the 8- and 16-bit
// signed types included).
#include <gtest/gtest.h>

#include <csignal>
#include <cstring>
#include <fstream>
#include <set>

#include "engine/api/client.hpp"
#include "engine/ingest/ingest.hpp"
#include "tests/engine/api/api_fixture.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

TEST(ApiAttributes, ScanInfoListsThemAndTheirTilesComeTyped) {
  TempDir dir;
  {
    std::ofstream ply(dir.Sub("c.ply"));
    ply << "ply\nformat ascii 1.0\nelement vertex 200\nproperty float x\nproperty float y\n"
           "property float z\nproperty float quality\nproperty short tilt\nproperty char "
           "rank\nend_header\n";
    for (int i = 0; i < 200; ++i)
      ply << 5 + i % 10 << " " << 0.1 * (i / 10) << " " << 0.05 * (i % 7) << " " << 0.5 * i << " "
          << -300 * (i % 5) << " " << i % 100 - 50 << "\n";
  }
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {dir.Sub("c.ply")};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  ASSERT_TRUE(Ingest(options, nullptr).ok());
  auto server = testing::StartTestServer(options.archive, {}, dir.Sub("server.err"));
  client::Client c(server->address());
  const client::ArchiveSummary info = c.Info();
  ASSERT_EQ(info.scans.size(), 1u);
  const auto& attributes = info.scans[0].attributes;
  ASSERT_EQ(attributes.size(), 3u);
  EXPECT_EQ(attributes[0].name, "quality");
  EXPECT_EQ(attributes[0].type, client::ChannelType::kFloat32);
  EXPECT_EQ(attributes[1].type, client::ChannelType::kInt16);
  EXPECT_EQ(attributes[2].type, client::ChannelType::kInt8);
  EXPECT_EQ(attributes[2].source, "PLY property 'rank'");
  client::TileQuery query;
  query.scan = "0";
  query.layer = "attributes";
  std::uint64_t points = 0;
  std::multiset<float> quality;
  c.Tiles(query, [&](client::Tile&& t) {
    ASSERT_TRUE(t.values.has_value());
    ASSERT_EQ(t.values->channels.size(), 3u);
    EXPECT_EQ(t.values->channels[1].type, client::ChannelType::kInt16);
    EXPECT_EQ(t.values->channels[2].values.size(), t.values->count);
    for (std::uint32_t i = 0; i < t.values->count; ++i) {
      float q;
      std::memcpy(&q, &t.values->channels[0].values[4 * i], 4);
      quality.insert(q);
    }
    points += t.values->count;
  });
  EXPECT_EQ(points, 200u);
  for (int i = 0; i < 200; ++i)
    EXPECT_EQ(quality.count(0.5f * static_cast<float>(i)), 1u) << i;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace asbuilt
