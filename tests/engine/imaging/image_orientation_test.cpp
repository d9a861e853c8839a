// The orientation rule of every image (index/projection.hpp): as seen from the scanner, zenith up
// and azimuth increasing to the left, whatever order the file's rows and columns run in.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstring>

#include "engine/formats/e57_file_writer.hpp"
#include "engine/imaging/image_render.hpp"
#include "engine/ingest/ingest.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

struct Grey {
  std::uint32_t width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;
};

Grey ReadPng(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  Grey png;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    ADD_FAILURE() << path << ": " << image.message;
    return png;
  }
  png.width = image.width;
  png.height = image.height;
  png.channels = PNG_IMAGE_SAMPLE_CHANNELS(image.format);
  png.pixels.resize(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, png.pixels.data(), 0, nullptr));
  return png;
}

// The analytic scan as a structured E57 whose rows and columns run the other way (row 0 at the
// bottom, column 0 at the largest azimuth), coloured by azimuth half.
void WriteReversedE57(const std::string& path, const testing::AnalyticScanSpec& spec,
                      const std::vector<testing::AnalyticCell>& cells) {
  auto out = std::move(OutputFile::Open(path).value());
  E57FileWriter writer(*out);
  ASSERT_TRUE(writer.Begin().ok());
  E57ScanFields fields;
  fields.name = "reversed";
  fields.rows = spec.rows;
  fields.columns = spec.columns;
  fields.colour = true;
  fields.bounds = {-20, -20, -20, 20, 20, 20};
  ASSERT_TRUE(writer.BeginScan(fields).ok());
  for (std::uint32_t c = 0; c < spec.columns; ++c)
    for (std::uint32_t r = 0; r < spec.rows; ++r) {
      const testing::AnalyticCell& cell = cells[std::size_t{c} * spec.rows + r];
      if (!cell.returned) continue;
      E57Point p;
      for (int k = 0; k < 3; ++k)
        p.position[k] = cell.measured[static_cast<std::size_t>(k)];
      p.intensity = 40000;
      p.rgb = std::atan2(p.position[1], p.position[0]) > 0
                  ? std::array<std::uint8_t, 3>{200, 10, 10}
                  : std::array<std::uint8_t, 3>{10, 10, 200};
      p.row = spec.rows - 1 - r;
      p.column = spec.columns - 1 - c;
      ASSERT_TRUE(writer.Point(p).ok());
    }
  ASSERT_TRUE(writer.EndScan().ok());
  ASSERT_TRUE(writer.Finish().ok());
  ASSERT_TRUE(out->Commit().ok());
}

// Pearson correlation of two images' pixels, the second upside down when asked.
double Correlation(const Grey& a, const Grey& b, bool flip) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const double n = static_cast<double>(a.pixels.size());
  for (std::uint32_t y = 0; y < a.height; ++y)
    for (std::uint32_t x = 0; x < a.width; ++x) {
      const double u = a.pixels[std::size_t{y} * a.width + x];
      const double v = b.pixels[std::size_t{flip ? b.height - 1 - y : y} * b.width + x];
      sa += u;
      sb += v;
      saa += u * u;
      sbb += v * v;
      sab += u * v;
    }
  return (n * sab - sa * sb) / std::sqrt((n * saa - sa * sa) * (n * sbb - sb * sb));
}

ScanInfo OnlyScan(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  return ReadScans(*store).value().at(0);
}

Grey Render(const std::string& archive, ImageKind kind, const std::string& png) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  ImageOptions options;
  options.kind = kind;
  if (kind != ImageKind::kColour) options.percentiles = Percentiles{0, 100};
  options.output = png;
  const auto summary = RenderImage(*store, OnlyScan(archive), options, nullptr);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  return ReadPng(png);
}

TEST(ImageOrientation, AScanLooksTheSameWhicheverWayItsFileRunsZenithUpAzimuthLeft) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;  // 360 x 120
  const auto cells = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("ptx"), spec, cells, 32);
  WriteReversedE57(dir.Sub("s.e57"), spec, cells);
  IngestOptions ingest;
  ingest.archive = dir.Sub("e57");
  ingest.files = {dir.Sub("s.e57")};
  ingest.tile_size = 32;
  ingest.progress = ProgressMode::kNone;
  ASSERT_TRUE(Ingest(ingest, nullptr).ok());
  const ScanInfo ptx = OnlyScan(dir.Sub("ptx")), e57 = OnlyScan(dir.Sub("e57"));
  // The two lattices run opposite ways in both angles.
  ASSERT_LT(ptx.azimuth_step * e57.azimuth_step, 0);
  ASSERT_LT(ptx.zenith_step * e57.zenith_step, 0);
  const Grey a = Render(dir.Sub("ptx"), ImageKind::kRange, dir.Sub("a.png"));
  const Grey b = Render(dir.Sub("e57"), ImageKind::kRange, dir.Sub("b.png"));
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  // The same picture (each image is stretched over its own value range, so compare by
  // correlation), not upside down as the E57's row order would have it (the range scene is
  // nearly the same all round in azimuth: left and right are checked by colour below).
  EXPECT_GT(Correlation(a, b, false), 0.995);
  EXPECT_LT(Correlation(a, b, true), 0.5);
  // Zenith up: the top rows look up at the far wall (9 m), the bottom ones down at the floor
  // (2 m): the range image is bright at the top, dark at the bottom.
  double top = 0, bottom = 0;
  for (std::uint32_t x = 0; x < a.width; ++x) {
    top += a.pixels[x];
    bottom += a.pixels[std::size_t{a.height - 1} * a.width + x];
  }
  EXPECT_GT(top, 2 * bottom);
  // Azimuth to the left: the colour image is red (azimuth > 0) on the left half of a scan whose
  // azimuths run from −180° to 180°, blue on the right.
  const Grey colour = Render(dir.Sub("e57"), ImageKind::kColour, dir.Sub("c.png"));
  ASSERT_EQ(colour.channels, 3u);
  std::size_t red_left = 0, blue_right = 0, returned = 0;
  for (std::uint32_t y = 0; y < colour.height; ++y)
    for (std::uint32_t x = 0; x < colour.width; ++x) {
      const std::uint8_t* p = &colour.pixels[(std::size_t{y} * colour.width + x) * 3];
      if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;
      ++returned;
      const bool left = x < colour.width / 2;
      red_left += left && p[0] > p[2];
      blue_right += !left && p[2] > p[0];
    }
  EXPECT_GT(red_left + blue_right, returned * 98 / 100);
}

TEST(ImageOrientation, AColourImageOfAScanWithoutColourIsRefused) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  const auto cells = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("ptx"), spec, cells, 32);
  auto store = std::move(OpenArchive(dir.Sub("ptx"), {.read_only = true}).value());
  ImageOptions options;
  options.kind = ImageKind::kColour;
  options.output = dir.Sub("c.png");
  const auto refused = RenderImage(*store, OnlyScan(dir.Sub("ptx")), options, nullptr);
  EXPECT_EQ(refused.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(refused.status().message().find("no colour"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
