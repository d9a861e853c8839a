// E57 images2D through the archive: ingest keeps each image's bytes (chunked under the scan's
// image keys) with its name, guid, pose and representation, and E57FileWriter writes them back,
// so E57 → archive → E57 → archive gives the same images byte for byte.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstring>

#include "engine/formats/e57_file_writer.hpp"
#include "engine/ingest/ingest.hpp"
#include "storage/archive_meta.hpp"
#include "storage/image_blob.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

// A 3 × 2 RGB PNG made with libpng, in memory.
std::string SmallPng() {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return {};
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t size) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), size);
      },
      nullptr);
  png_set_IHDR(png, info, 3, 2, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_byte rows[2][9] = {{255, 0, 0, 0, 255, 0, 0, 0, 255}, {9, 9, 9, 99, 99, 99, 200, 200, 200}};
  for (auto& row : rows)
    png_write_row(png, row);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// JPEG markers around bytes that fill more than one storage chunk.
std::string JpegSignatureBlob() {
  std::string out = "\xFF\xD8\xFF\xE0";
  out.resize(kImageChunkBytes + 12345);
  std::uint32_t state = 7;
  for (std::size_t i = 4; i < out.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    out[i] = static_cast<char>(state >> 24);
  }
  out += "\xFF\xD9";
  return out;
}

testing::E57TestScan Scan() {
  testing::E57TestScan scan;
  scan.name = "station";
  scan.guid = "{station}";
  scan.records = 400;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    p.a = 3 + 0.01 * static_cast<double>(i % 20);
    p.b = -1 + 0.1 * static_cast<double>(i / 20);
    p.c = 0.5;
    p.intensity = static_cast<double>(i % 4096);
    return p;
  };
  return scan;
}

IngestOptions Options(const std::string& archive, const std::string& file) {
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  return options;
}

struct Kept {
  ScanInfo scan;
  std::vector<std::string> bytes;  // per image
};

Kept Ingested(const std::string& archive, const std::string& file) {
  auto report = Ingest(Options(archive, file), nullptr);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  Kept kept;
  kept.scan = std::move(ReadScans(snapshot).value()).at(0);
  for (std::size_t k = 0; k < kept.scan.images.size(); ++k) {
    std::string& bytes = kept.bytes.emplace_back();
    EXPECT_TRUE(ForEachImageChunk(snapshot, kept.scan.id, static_cast<std::uint16_t>(k),
                                  kept.scan.images[k].bytes,
                                  [&](std::span<const std::uint8_t> run) {
                                    bytes.append(reinterpret_cast<const char*>(run.data()),
                                                 run.size());
                                    return Status::Ok();
                                  })
                    .ok());
  }
  return kept;
}

std::vector<testing::E57TestImage> Images() {
  testing::E57TestImage photo{"photo", "pinhole", "png", "{station}", 3, 2, SmallPng()};
  photo.guid = "{photo}";
  photo.pose = {0.5, 0.5, 0.5, 0.5, 1, 2, 3};
  photo.parameters = {{"focalLength", 0.035},
                      {"pixelWidth", 1e-5},
                      {"pixelHeight", 1e-5},
                      {"principalPointX", 1.5},
                      {"principalPointY", 1.0}};
  testing::E57TestImage pano{"pano", "spherical", "jpeg", "", 8000, 4000, JpegSignatureBlob()};
  pano.guid = "{pano}";
  pano.parameters = {{"pixelWidth", 0.000785}, {"pixelHeight", 0.000785}};
  return {photo, pano};
}

TEST(E57Images, IngestKeepsTheirBytesAndWhatTheFileSaysOfThem) {
  TempDir dir;
  const auto images = Images();
  ASSERT_EQ(images[0].bytes.substr(1, 3), "PNG");
  testing::WriteE57File(dir.Sub("in.e57"), {Scan()}, images);
  const Kept kept = Ingested(dir.Sub("a"), dir.Sub("in.e57"));
  ASSERT_EQ(kept.scan.images.size(), 2u);
  const SourceImage& photo = kept.scan.images[0];
  EXPECT_EQ(photo.name, "photo");
  EXPECT_EQ(photo.guid, "{photo}");
  EXPECT_EQ(photo.associated_scan_guid, "{station}");
  EXPECT_EQ(photo.representation, "pinhole");
  EXPECT_EQ(photo.encoding, "png");
  EXPECT_EQ(photo.width, 3u);
  EXPECT_EQ(photo.height, 2u);
  EXPECT_TRUE(photo.stored);
  EXPECT_EQ(photo.pose, (std::vector<double>{0.5, 0.5, 0.5, 0.5, 1, 2, 3}));
  EXPECT_EQ(photo.parameters, images[0].parameters);
  EXPECT_EQ(kept.bytes[0], images[0].bytes);
  const SourceImage& pano = kept.scan.images[1];
  EXPECT_EQ(pano.encoding, "jpeg");
  EXPECT_EQ(pano.bytes, images[1].bytes.size());
  EXPECT_TRUE(pano.pose.empty());
  EXPECT_EQ(kept.bytes[1], images[1].bytes);  // two chunks
}

TEST(E57Images, WrittenBackByTheE57WriterTheyRoundTrip) {
  TempDir dir;
  const auto images = Images();
  testing::WriteE57File(dir.Sub("in.e57"), {Scan()}, images);
  const Kept first = Ingested(dir.Sub("a"), dir.Sub("in.e57"));
  ASSERT_EQ(first.scan.images.size(), 2u);
  // Out as E57 with the scan's images: the points (any) and WriteScanImages.
  {
    auto out = std::move(OutputFile::Open(dir.Sub("out.e57")).value());
    E57FileWriter writer(*out);
    ASSERT_TRUE(writer.Begin().ok());
    E57ScanFields fields;
    fields.name = "station";
    fields.bounds = {-5, -5, -5, 5, 5, 5};
    ASSERT_TRUE(writer.BeginScan(fields).ok());
    for (int i = 0; i < 10; ++i) {
      E57Point p;
      p.position[0] = 1 + 0.1 * i;
      ASSERT_TRUE(writer.Point(p).ok());
    }
    ASSERT_TRUE(writer.EndScan().ok());
    auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
    const Status written = WriteScanImages(*store, first.scan, writer);
    ASSERT_TRUE(written.ok()) << written.ToString();
    ASSERT_TRUE(writer.Finish().ok());
    ASSERT_TRUE(out->Commit().ok());
  }
  const Kept second = Ingested(dir.Sub("b"), dir.Sub("out.e57"));
  ASSERT_EQ(second.scan.images.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    SourceImage a = first.scan.images[k], b = second.scan.images[k];
    EXPECT_FALSE(b.associated_scan_guid.empty());  // the written scan's own guid
    a.associated_scan_guid = b.associated_scan_guid = "";
    EXPECT_EQ(a, b) << a.name;
    EXPECT_EQ(second.bytes[k], first.bytes[k]) << a.name;
  }
}

TEST(E57Images, ABlobSectionThatIsNoBlobIsBadInputAndLeavesNoScan) {
  TempDir dir;
  auto images = Images();
  images[0].section_id = 1;
  testing::WriteE57File(dir.Sub("bad.e57"), {Scan()}, images);
  auto report = Ingest(Options(dir.Sub("a"), dir.Sub("bad.e57")), nullptr);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kBadInput);
  EXPECT_NE(report.status().message().find("image 'photo': its blob section has id 1"),
            std::string::npos)
      << report.status().message();
}

TEST(E57Images, AnImageWriterThatIsGivenTooFewBytesRefuses) {
  TempDir dir;
  auto out = std::move(OutputFile::Open(dir.Sub("x.e57")).value());
  E57FileWriter writer(*out);
  ASSERT_TRUE(writer.Begin().ok());
  E57ImageFields image;
  image.name = "short";
  ASSERT_TRUE(writer.BeginImage(image, 10).ok());
  const std::uint8_t five[5] = {1, 2, 3, 4, 5};
  ASSERT_TRUE(writer.ImageBytes(five).ok());
  EXPECT_EQ(writer.EndImage().code(), StatusCode::kInvalidArgument);
  image.encoding = "gif";
  EXPECT_EQ(writer.BeginImage(image, 1).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
