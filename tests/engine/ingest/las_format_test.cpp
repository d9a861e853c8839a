// LAS: small files of every version and point format written here and read back, header checks,
// LAZ refused (a stray LASzip record in an uncompressed file read and said), progress within its
// total, and ingest binned around the bounding-box centre or --origin.
#include "engine/ingest/formats/las_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>

#include "engine/formats/las_file_writer.hpp"
#include "engine/formats/output_file.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

struct LasPoint {
  double x, y, z;
  std::uint16_t intensity;
  std::uint16_t rgb[3];
  bool withheld;
};

struct LasSpec {
  unsigned minor = 4;
  unsigned format = 0;
  std::uint16_t extra_bytes = 0;  // after the format's fields
  double scale = 0.001;
  double offset[3] = {1000, 2000, 10};
  bool compressed_bit = false, laszip_vlr = false;
  std::optional<std::uint64_t> legacy_count, count64;  // default: the true count (legacy 0 for
                                                       // formats 6-10 in 1.4)
  std::optional<std::uint32_t> data_offset;
};

const std::uint16_t kLength[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
const int kRgb[11] = {-1, -1, 20, 28, -1, 28, -1, 30, 30, -1, 30};

template <typename T>
void Put(std::string& out, std::size_t at, T v) {
  if (out.size() < at + sizeof v) out.resize(at + sizeof v, '\0');
  std::memcpy(out.data() + at, &v, sizeof v);
}

std::string LasBytes(const LasSpec& spec, const std::vector<LasPoint>& points) {
  const std::uint16_t header = spec.minor <= 2 ? 227 : spec.minor == 3 ? 235 : 375;
  std::string vlr;
  if (spec.laszip_vlr) {
    vlr.resize(54 + 4, '\0');
    std::memcpy(vlr.data() + 2, "laszip encoded", 14);
    Put<std::uint16_t>(vlr, 18, 22204);
    Put<std::uint16_t>(vlr, 20, 4);
  }
  const std::uint16_t length = kLength[spec.format] + spec.extra_bytes;
  std::string out(header, '\0');
  std::memcpy(out.data(), "LASF", 4);
  out[24] = 1;
  out[25] = static_cast<char>(spec.minor);
  Put<std::uint16_t>(out, 94, header);
  Put<std::uint32_t>(out, 96,
                     spec.data_offset.value_or(header + static_cast<std::uint32_t>(vlr.size())));
  Put<std::uint32_t>(out, 100, spec.laszip_vlr ? 1 : 0);
  out[104] = static_cast<char>(spec.format | (spec.compressed_bit ? 0x80 : 0));
  Put<std::uint16_t>(out, 105, length);
  const std::uint64_t n = points.size();
  Put<std::uint32_t>(
      out, 107, static_cast<std::uint32_t>(spec.legacy_count.value_or(spec.format >= 6 ? 0 : n)));
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const LasPoint& p : points) {
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  for (int k = 0; k < 3; ++k) {
    Put<double>(out, 131 + 8 * static_cast<std::size_t>(k), spec.scale);
    Put<double>(out, 155 + 8 * static_cast<std::size_t>(k), spec.offset[k]);
    Put<double>(out, 179 + 16 * static_cast<std::size_t>(k), hi[k]);
    Put<double>(out, 187 + 16 * static_cast<std::size_t>(k), lo[k]);
  }
  if (spec.minor >= 4) Put<std::uint64_t>(out, 247, spec.count64.value_or(n));
  out += vlr;
  for (const LasPoint& p : points) {
    std::string record(length, '\0');
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k)
      Put<std::int32_t>(
          record, 4 * static_cast<std::size_t>(k),
          static_cast<std::int32_t>(std::llround((v[k] - spec.offset[k]) / spec.scale)));
    Put<std::uint16_t>(record, 12, p.intensity);
    if (p.withheld) record[15] = static_cast<char>(spec.format < 6 ? 0x80 : 0x04);
    if (kRgb[spec.format] >= 0)
      for (std::size_t k = 0; k < 3; ++k)
        Put<std::uint16_t>(record, static_cast<std::size_t>(kRgb[spec.format]) + 2 * k, p.rgb[k]);
    out += record;
  }
  return out;
}

std::vector<LasPoint> SamplePoints(bool eight_bit_colour = false) {
  std::vector<LasPoint> points;
  for (int i = 0; i < 500; ++i) {
    const double a = i * 0.7, r = 5 + (i % 17) * 0.3;
    LasPoint p{1000 + r * std::cos(a),
               2000 + r * std::sin(a),
               10 + 0.01 * i,
               static_cast<std::uint16_t>(i * 131 % 65536),
               {static_cast<std::uint16_t>(i * 257 % 65536), static_cast<std::uint16_t>(i * 97),
                static_cast<std::uint16_t>(65535 - i)},
               i % 50 == 7};
    if (eight_bit_colour)
      for (auto& c : p.rgb)
        c = static_cast<std::uint16_t>(c % 256);
    points.push_back(p);
  }
  return points;
}

struct Read {
  std::vector<std::array<double, 3>> xyz;
  std::vector<float> intensity;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::vector<std::uint8_t> flags;  // classification_flags
  std::uint64_t records = 0;
};

Result<Read> ReadLas(const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(auto reader, OpenLasReader(path, "f.las"));
  Read read;
  PassOptions pass;
  pass.chunk_bytes = 1000;
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(*reader, pass, nullptr, [&](PointBatch& b) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      ++read.records;
      if (!b.valid[i]) continue;
      read.xyz.push_back({b.xyz[3 * i], b.xyz[3 * i + 1], b.xyz[3 * i + 2]});
      read.intensity.push_back(b.intensity[i]);
      if (!b.rgb.empty()) read.rgb.push_back({b.rgb[3 * i], b.rgb[3 * i + 1], b.rgb[3 * i + 2]});
      const AttributeLayout& layout = reader->header().attributes;
      const AttributeField* flags = layout.Find("classification_flags");
      if (flags) read.flags.push_back(b.attributes[layout.record_bytes() * i + flags->offset]);
    }
    return Status::Ok();
  }));
  return read;
}

TEST(LasFormat, EveryVersionAndPointFormatReadsBackItsPoints) {
  TempDir dir;
  const auto points = SamplePoints();
  int files = 0;
  for (unsigned minor : {2u, 3u, 4u}) {
    const unsigned formats = minor == 2 ? 4 : minor == 3 ? 6 : 11;
    for (unsigned format = 0; format < formats; ++format) {
      for (std::uint16_t extra : {std::uint16_t{0}, std::uint16_t{5}}) {
        LasSpec spec;
        spec.minor = minor;
        spec.format = format;
        spec.extra_bytes = extra;
        const std::string path = dir.Sub("f.las");
        std::ofstream(path, std::ios::binary) << LasBytes(spec, points);
        ++files;
        auto read = ReadLas(path);
        const std::string what = "1." + std::to_string(minor) + " format " +
                                 std::to_string(format) + " extra " + std::to_string(extra);
        ASSERT_TRUE(read.ok()) << what << ": " << read.status().ToString();
        EXPECT_EQ(read->records, points.size()) << what;
        std::size_t j = 0;
        for (const LasPoint& p : points) {
          ASSERT_LT(j, read->xyz.size()) << what;
          // Withheld points are stored, their flag kept (bit 2 in either numbering).
          ASSERT_EQ(read->flags.size(), read->xyz.size()) << what;
          EXPECT_EQ(read->flags[j], p.withheld ? 4 : 0) << what;
          EXPECT_NEAR(read->xyz[j][0], p.x, 0.5e-3 + 1e-9) << what;
          EXPECT_NEAR(read->xyz[j][1], p.y, 0.5e-3 + 1e-9) << what;
          EXPECT_NEAR(read->xyz[j][2], p.z, 0.5e-3 + 1e-9) << what;
          EXPECT_FLOAT_EQ(read->intensity[j], p.intensity / 65535.0f) << what;
          if (kRgb[format] >= 0) {
            EXPECT_EQ(read->rgb[j][0], p.rgb[0] >> 8) << what;
            EXPECT_EQ(read->rgb[j][2], p.rgb[2] >> 8) << what;
          } else {
            EXPECT_TRUE(read->rgb.empty()) << what;
          }
          ++j;
        }
        EXPECT_EQ(j, read->xyz.size()) << what;
      }
    }
  }
  EXPECT_EQ(files, 2 * (4 + 6 + 11));
  // Colour written as 8-bit values is kept as it is.
  LasSpec spec;
  spec.format = 7;
  const auto eight = SamplePoints(true);
  std::ofstream(dir.Sub("f.las"), std::ios::binary) << LasBytes(spec, eight);
  auto read = ReadLas(dir.Sub("f.las"));
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->rgb[1][0], eight[1].rgb[0]);
  EXPECT_EQ(read->rgb[1][1], eight[1].rgb[1]);
}

TEST(LasFormat, HeadersThatDisagreeWithTheFileAreRefusedNamingTheByte) {
  TempDir dir;
  const auto points = SamplePoints();
  struct Case {
    std::string name;
    LasSpec spec;
    std::string expected;
    StatusCode code = StatusCode::kBadInput;
    std::size_t cut = 0;  // bytes cut off the end
  };
  std::vector<Case> cases;
  auto add = [&](std::string name, auto change, std::string expected,
                 StatusCode code = StatusCode::kBadInput, std::size_t cut = 0) {
    LasSpec spec;
    change(spec);
    cases.push_back({std::move(name), spec, std::move(expected), code, cut});
  };
  add(
      "count",
      [](LasSpec& s) {
        s.minor = 2;
        s.legacy_count = 501;
      },
      "byte 107: the header declares 501 points of 20 bytes from byte 227");
  add(
      "truncated", [](LasSpec&) {}, "byte 107: the header declares 500 points",
      StatusCode::kBadInput, 7);
  add(
      "count64", [](LasSpec& s) { s.count64 = 499; },
      "byte 247: the 64-bit point count 499 disagrees");
  add(
      "offset", [](LasSpec& s) { s.data_offset = 100; }, "byte 96: the point data offset 100");
  add(
      "laz",
      [](LasSpec& s) {
        s.format = 3;
        s.compressed_bit = true;
      },
      "LAZ must be decompressed first", StatusCode::kUnsupported);
  add(
      "version", [](LasSpec& s) { s.minor = 5; }, "byte 24: LAS version 1.5",
      StatusCode::kUnsupported);
  for (const Case& c : cases) {
    std::string bytes = LasBytes(c.spec, points);
    bytes.resize(bytes.size() - c.cut);
    const std::string path = dir.Sub(c.name + ".las");
    std::ofstream(path, std::ios::binary) << bytes;
    auto reader = OpenLasReader(path, c.name + ".las");
    ASSERT_FALSE(reader.ok()) << c.name;
    EXPECT_EQ(reader.status().code(), c.code) << reader.status().ToString();
    EXPECT_NE(reader.status().message().find(c.name + ".las: "), std::string::npos)
        << reader.status().message();
    EXPECT_NE(reader.status().message().find(c.expected), std::string::npos)
        << c.name << ": " << reader.status().message();
  }
  // A record shorter than the format's fields.
  std::string bytes = LasBytes(LasSpec{}, points);
  Put<std::uint16_t>(bytes, 105, 19);
  std::ofstream(dir.Sub("short.las"), std::ios::binary) << bytes;
  auto reader = OpenLasReader(dir.Sub("short.las"), "short.las");
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("short.las: byte 105"), std::string::npos);
  // Bounds that are not a box (max x below min x) leave no origin: refused, unless the caller
  // bins around --origin, as the message suggests.
  std::string unbounded = LasBytes(LasSpec{}, points);
  Put<double>(unbounded, 179, -1e9);
  std::ofstream(dir.Sub("box.las"), std::ios::binary) << unbounded;
  auto refused = OpenLasReader(dir.Sub("box.las"), "box.las");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("box.las: byte 179"), std::string::npos);
  EXPECT_NE(refused.status().message().find("--origin"), std::string::npos);
  auto with_origin = OpenLasReader(dir.Sub("box.las"), "box.las", true);
  ASSERT_TRUE(with_origin.ok()) << with_origin.status().ToString();
  EXPECT_FALSE((*with_origin)->header().viewpoint.has_value());
}

// A file of LasFileWriter's with a "laszip encoded" record spliced in after the header (the VLR
// count and the data offset moved past it) while the format byte says uncompressed.
std::string WriterLasWithLaszipRecord(const TempDir& dir, std::size_t points) {
  const std::string plain = dir.Sub("plain.las");
  {
    auto out = std::move(OutputFile::Open(plain).value());
    asbuilt::LasFields fields;
    fields.quantum = 1e-3;
    fields.bounds = {-10, -10, -10, 10, 10, 10};
    asbuilt::LasFileWriter writer(*out, fields);
    EXPECT_TRUE(writer.Begin().ok());
    for (std::size_t i = 0; i < points; ++i) {
      asbuilt::LasPoint p;
      const double a = 0.01 * static_cast<double>(i);
      p.position[0] = 5 * std::cos(a);
      p.position[1] = 5 * std::sin(a);
      p.position[2] = 0.001 * static_cast<double>(i % 1000);
      p.intensity = static_cast<std::uint16_t>(i);
      EXPECT_TRUE(writer.Point(p).ok());
    }
    EXPECT_TRUE(writer.Finish().ok());
    EXPECT_TRUE(out->Commit().ok());
  }
  std::ifstream in(plain, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t data_offset = 0, vlrs = 0;
  std::memcpy(&data_offset, bytes.data() + 96, 4);
  std::memcpy(&vlrs, bytes.data() + 100, 4);
  EXPECT_EQ(bytes[104] & 0xC0, 0);  // the format byte says uncompressed
  std::string vlr(54 + 34, '\0');
  std::memcpy(vlr.data() + 2, "laszip encoded", 14);
  Put<std::uint16_t>(vlr, 18, 22204);
  Put<std::uint16_t>(vlr, 20, 34);
  bytes.insert(data_offset, vlr);
  Put<std::uint32_t>(bytes, 96, data_offset + static_cast<std::uint32_t>(vlr.size()));
  Put<std::uint32_t>(bytes, 100, vlrs + 1);
  const std::string path = dir.Sub("stray.las");
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(LasFormat, StrayLaszipRecordIsReadAsTheFormatByteSaysAndNoted) {
  TempDir dir;
  const std::string path = WriterLasWithLaszipRecord(dir, 3000);
  auto read = ReadLas(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->records, 3000u);
  EXPECT_NEAR(read->xyz[0][0], 5.0, 1e-3);
  EXPECT_NEAR(read->xyz[100][1], 5 * std::sin(1.0), 1e-3);
  auto reader = OpenLasReader(path, "stray.las");
  ASSERT_TRUE(reader.ok());
  const std::vector<std::string> notes = (*reader)->notes();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("stray.las: byte 375: a stray LASzip record (\"laszip encoded\" 22204) "
                          "although the point data format byte says uncompressed"),
            std::string::npos)
      << notes[0];

  // Through the driver: ingested, and the report says it.
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {path};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->files[0].scans[0].stats.records, 3000u);
  bool said = false;
  for (const std::string& note : report->files[0].notes)
    said = said || note.find("a stray LASzip record") != std::string::npos;
  EXPECT_TRUE(said);
}

// Progress counts bytes of the point records from the data offset: two passes over a LAS file
// with a header and a VLR before its points reach exactly 2 × data_bytes, never more (they
// counted the header's bytes in each pass, and so ran past the total).
TEST(LasFormat, ProgressOfTwoPassesReachesItsTotalAndNoMore) {
  TempDir dir;
  const std::string path = WriterLasWithLaszipRecord(dir, 20000);
  auto reader = OpenLasReader(path, "stray.las");
  ASSERT_TRUE(reader.ok());
  const std::uint64_t span = (*reader)->data_bytes();
  EXPECT_EQ(span, 20000u * 30u);  // format 6 records
  EXPECT_EQ((*reader)->data_offset(), 375u + 88u);
  ProgressReporter reporter("ingest", 2 * span, "bytes", ProgressMode::kNone);
  PassOptions pass;
  pass.chunk_bytes = 4096;
  for (int k = 0; k < 2; ++k) {
    if (k > 0) {
      ASSERT_TRUE((*reader)->Rewind().ok());
    }
    ByteProgress bytes{&reporter};
    bytes.Start(**reader);
    ASSERT_TRUE(ForEachBatch(**reader, pass, nullptr, [&](PointBatch& b) {
                  bytes.To(b.end_offset, b.size());
                  EXPECT_LE(reporter.done(), reporter.total());
                  return Status::Ok();
                }).ok());
    EXPECT_EQ(reporter.done(), (k + 1) * span);
  }
  EXPECT_EQ(reporter.rate_items(), 40000u);
}

TEST(LasIngest, BinsAroundTheBoundingBoxCentreOrTheGivenOrigin) {
  TempDir dir;
  LasSpec spec;
  spec.format = 3;
  spec.minor = 2;
  const auto points = SamplePoints();
  std::ofstream(dir.Sub("site.las"), std::ios::binary) << LasBytes(spec, points);
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {dir.Sub("site.las")};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->files[0].scans.size(), 1u);
  const ScanInfo& scan = report->files[0].scans[0];
  EXPECT_EQ(scan.name, "site-0");
  EXPECT_TRUE(scan.has_colour);
  EXPECT_FALSE(scan.structured);
  ASSERT_FALSE(report->files[0].notes.empty());
  EXPECT_NE(report->files[0].notes[0].find("LAS has no scanner position: points binned around "
                                           "the centre of the header's bounding box"),
            std::string::npos)
      << report->files[0].notes[0];
  // The centre of the bounds the header declares.
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const LasPoint& p : points) {
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  EXPECT_DOUBLE_EQ(scan.pose[3], (lo[0] + hi[0]) / 2);
  EXPECT_DOUBLE_EQ(scan.pose[7], (lo[1] + hi[1]) / 2);
  EXPECT_DOUBLE_EQ(scan.pose[11], (lo[2] + hi[2]) / 2);
  EXPECT_EQ(scan.stats.points, points.size());  // the 10 withheld ones too
  EXPECT_EQ(scan.attributes.size(), 10u);       // format 3: returns, flags, class, angle, ids, time
  EXPECT_GE(scan.stats.bbox_world[0], lo[0] - 1e-3);
  EXPECT_LE(scan.stats.bbox_world[3], hi[0] + 1e-3);

  options.archive = dir.Sub("b");
  options.origin = std::array<double, 3>{1000, 2000, 0};
  report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->files[0].scans[0].pose[3], 1000);
  EXPECT_EQ(report->files[0].scans[0].pose[11], 0);
  EXPECT_NE(report->files[0].notes[0].find("binned around --origin (1000.0000, 2000.0000, 0.0000)"),
            std::string::npos)
      << report->files[0].notes[0];

  // LAZ through the driver: refused, nothing in the archive.
  spec.compressed_bit = true;
  std::ofstream(dir.Sub("site.laz"), std::ios::binary) << LasBytes(spec, points);
  options.files = {dir.Sub("site.laz")};
  report = Ingest(options, nullptr);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.status().message().find("site.laz: byte 104: point data format 131 has the "
                                           "compression bit set: LAZ must be decompressed first"),
            std::string::npos)
      << report.status().message();
  EXPECT_EQ(DetectFormat("LASF\x01\x02", "f").value(), InputFormat::kLas);
}

}  // namespace
}  // namespace asbuilt
