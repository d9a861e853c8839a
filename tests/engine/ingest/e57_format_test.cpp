// The E57 reader's layers on the real files of ../shared/data/real/e57: pages and checksums, the
// XML section, compressed vectors (bit-packed, scaled integers, floats of both precisions) and
// the scan readers' points, checked against what the files declare and against values read off
// the files by hand once (a separate Python decoder of the same bytes; see the comments).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "engine/ingest/formats/e57_pages.hpp"
#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/formats/e57_vector.hpp"
#include "engine/ingest/formats/e57_xml.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;
const std::string kE57 = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/e57";
const char* const kFiles[] = {
    "A_B.e57",        "ColourRepresentation.e57", "bunnyDouble.e57",
    "bunnyInt32.e57", "testWithNormals.e57",      "translationWithoutRotation.e57"};

#define SKIP_WITHOUT_REAL_E57()       \
  if (!std::filesystem::exists(kE57)) \
  GTEST_SKIP() << kE57 << " is absent (the real E57 files are not part of the repo)"

std::shared_ptr<const E57File> OpenE57(const std::string& path) {
  auto file = E57File::Open(path, std::filesystem::path(path).filename().string(), 64u << 20);
  EXPECT_TRUE(file.ok()) << file.status().ToString();
  return file.ok() ? *file : nullptr;
}

struct Points {
  std::vector<std::array<double, 3>> xyz;  // returned points, in file order
  std::vector<float> intensity;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::uint64_t records = 0, invalid = 0;
};

Result<Points> ReadAll(PointReader& reader, std::size_t chunk_bytes = 1u << 12) {
  Points points;
  PassOptions pass;
  pass.threads = 2;
  pass.chunk_bytes = chunk_bytes;  // small chunks: many runs start mid-byte and mid-packet
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, nullptr, [&](PointBatch& b) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      ++points.records;
      if (!b.valid[i]) {
        ++points.invalid;
        continue;
      }
      points.xyz.push_back({b.xyz[3 * i], b.xyz[3 * i + 1], b.xyz[3 * i + 2]});
      points.intensity.push_back(b.intensity[i]);
      if (!b.rgb.empty()) points.rgb.push_back({b.rgb[3 * i], b.rgb[3 * i + 1], b.rgb[3 * i + 2]});
    }
    return Status::Ok();
  }));
  return points;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(E57Pages, Crc32cMatchesTheCastagnoliCheckValue) {
  const std::string text = "123456789";
  EXPECT_EQ(Crc32c({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}), 0xE3069283u);
  std::vector<std::uint8_t> zeros(1020, 0);
  EXPECT_EQ(Crc32c(zeros), Crc32c(std::span<const std::uint8_t>(zeros).first(1020)));
}

TEST(E57Pages, LogicalAndPhysicalOffsetsSkipTheChecksums) {
  EXPECT_EQ(E57PagedFile::ToLogical(0), 0u);
  EXPECT_EQ(E57PagedFile::ToLogical(1019), 1019u);
  EXPECT_EQ(E57PagedFile::ToLogical(1024), 1020u);
  EXPECT_EQ(E57PagedFile::ToPhysical(1020), 1024u);
  EXPECT_EQ(E57PagedFile::ToPhysical(2041), 2 * 1024u + 1u);
  EXPECT_FALSE(E57PagedFile::IsPayload(1020));
  EXPECT_TRUE(E57PagedFile::IsPayload(1024));
  for (std::uint64_t l : {0ull, 5ull, 1019ull, 1020ull, 99999ull})
    EXPECT_EQ(E57PagedFile::ToLogical(E57PagedFile::ToPhysical(l)), l);
}

TEST(E57Pages, RealFilesOpenAndEveryPageChecksOut) {
  SKIP_WITHOUT_REAL_E57();
  for (const char* name : kFiles) {
    auto file = E57PagedFile::Open(kE57 + "/" + name, name);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    EXPECT_EQ((*file)->header().major, 1u);
    EXPECT_EQ((*file)->header().page_size, 1024u);
    EXPECT_EQ((*file)->physical_size(), std::filesystem::file_size(kE57 + "/" + name));
    std::vector<std::uint8_t> all(static_cast<std::size_t>((*file)->logical_size()));
    EXPECT_TRUE((*file)->Read(0, all, "the file").ok()) << name;
  }
}

TEST(E57Pages, FlippedByteAndTruncationNameThePage) {
  SKIP_WITHOUT_REAL_E57();
  TempDir dir;
  const std::string bytes = ReadBytes(kE57 + "/bunnyInt32.e57");
  std::string flipped = bytes;
  flipped[5 * 1024 + 100] ^= 0x10;
  WriteBytes(dir.Sub("flipped.e57"), flipped);
  auto file = E57PagedFile::Open(dir.Sub("flipped.e57"), "flipped.e57");
  ASSERT_TRUE(file.ok());  // page 0 is intact
  std::vector<std::uint8_t> all(static_cast<std::size_t>((*file)->logical_size()));
  const Status read = (*file)->Read(0, all, "the points");
  EXPECT_EQ(read.code(), StatusCode::kBadInput);
  EXPECT_NE(read.message().find("flipped.e57: page 5 (bytes 5120..6143): checksum mismatch"),
            std::string::npos)
      << read.message();

  WriteBytes(dir.Sub("cut.e57"), bytes.substr(0, bytes.size() - 1500));
  auto cut = E57PagedFile::Open(dir.Sub("cut.e57"), "cut.e57");
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.status().code(), StatusCode::kBadInput);
  const std::uint64_t page = (bytes.size() - 1500) / 1024;
  EXPECT_NE(cut.status().message().find("cut.e57: page " + std::to_string(page) + ": truncated"),
            std::string::npos)
      << cut.status().message();

  WriteBytes(dir.Sub("header.e57"), "ASTM-E57" + std::string(40, '\0'));
  auto header = E57PagedFile::Open(dir.Sub("header.e57"), "header.e57");
  ASSERT_FALSE(header.ok());
  EXPECT_NE(header.status().message().find("header.e57"), std::string::npos);
}

TEST(E57Xml, RealFilesDeclareTheirScansPrototypesAndPoses) {
  SKIP_WITHOUT_REAL_E57();
  auto ab = OpenE57(kE57 + "/A_B.e57");
  ASSERT_TRUE(ab);
  const auto& scans = ab->document().scans;
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].name, "B2 - Cloud");
  EXPECT_EQ(scans[1].name, "A4 - Cloud");
  EXPECT_EQ(scans[0].record_count, 2u);
  EXPECT_EQ(scans[1].record_count, 4u);
  EXPECT_EQ(scans[0].points_offset, 48u);
  EXPECT_EQ(scans[1].points_offset, 140u);
  ASSERT_EQ(scans[0].prototype.size(), 7u);
  EXPECT_EQ(scans[0].prototype[0].type, E57FieldType::kFloat);
  EXPECT_EQ(scans[0].prototype[4].name, "colorRed");
  EXPECT_EQ(scans[0].prototype[4].bits, 8u);
  ASSERT_TRUE(scans[1].intensity_limits);
  EXPECT_DOUBLE_EQ(scans[1].intensity_limits->maximum, 257.89602661132812);
  EXPECT_TRUE(ab->document().images.empty());

  auto bunny = OpenE57(kE57 + "/bunnyInt32.e57");
  ASSERT_TRUE(bunny);
  const E57Scan& b = bunny->document().scans.at(0);
  EXPECT_EQ(b.record_count, 30571u);
  ASSERT_EQ(b.prototype.size(), 4u);
  EXPECT_EQ(b.prototype[0].type, E57FieldType::kScaledInteger);
  EXPECT_EQ(b.prototype[0].bits, 32u);
  EXPECT_DOUBLE_EQ(b.prototype[0].scale, 9.9999999999999995e-007);
  EXPECT_EQ(b.prototype[3].name, "cartesianInvalidState");
  EXPECT_EQ(b.prototype[3].bits, 1u);
  EXPECT_EQ(OpenE57(kE57 + "/bunnyDouble.e57")->document().scans.at(0).prototype[0].type,
            E57FieldType::kDouble);

  auto colour = OpenE57(kE57 + "/ColourRepresentation.e57");
  ASSERT_TRUE(colour);
  const E57Scan& c = colour->document().scans.at(0);
  EXPECT_EQ(c.record_count, 153u);
  EXPECT_EQ(c.prototype[0].bits, 10u);  // -500..500
  EXPECT_EQ(c.FieldIndex("las:pointSourceId"), 5);
  EXPECT_EQ(c.prototype[static_cast<std::size_t>(c.FieldIndex("colorRed"))].bits, 16u);

  auto moved = OpenE57(kE57 + "/translationWithoutRotation.e57");
  ASSERT_TRUE(moved);
  const E57Scan& t = moved->document().scans.at(0);
  EXPECT_EQ(t.translation, (std::array<double, 3>{4, 5, 6}));
  EXPECT_EQ(t.rotation, (std::array<double, 4>{1, 0, 0, 0}));
  const auto pose = t.PoseMatrix();
  EXPECT_EQ(pose[3], 4);
  EXPECT_EQ(pose[7], 5);
  EXPECT_EQ(pose[11], 6);
  ASSERT_TRUE(t.index_bounds);  // declared, but no rowIndex / columnIndex fields: unstructured
  EXPECT_EQ(t.index_bounds->row_maximum, 3);
}

TEST(E57Xml, DocumentsThatBreakTheStandardAreRefusedWithTheirPlace) {
  const std::string head =
      "<?xml version=\"1.0\"?><e57Root type=\"Structure\">"
      "<formatName type=\"String\"><![CDATA[ASTM E57 3D Imaging Data File]]></formatName>"
      "<guid type=\"String\">g</guid><versionMajor type=\"Integer\">1</versionMajor>"
      "<versionMinor type=\"Integer\"/>";
  auto points = [](const std::string& prototype,
                   const std::string& attributes = "fileOffset=\"48\" recordCount=\"2\"") {
    return "<data3D type=\"Vector\"><vectorChild type=\"Structure\"><guid type=\"String\">s"
           "</guid><points type=\"CompressedVector\" " +
           attributes + "><prototype type=\"Structure\">" + prototype +
           "</prototype><codecs type=\"Vector\"/></points></vectorChild></data3D>";
  };
  const std::string xyz =
      "<cartesianX type=\"Float\"/><cartesianY type=\"Float\"/><cartesianZ type=\"Float\"/>";
  struct Case {
    std::string xml, expected;
  };
  const Case cases[] = {
      {"<e57Root", "does not parse"},
      {"<?xml version=\"1.0\"?><root type=\"Structure\"/>", "not e57Root"},
      {head + "</e57Root>", ""},  // valid, no scans
      {head + "<x/></e57Root>", "/x: element has no type attribute"},
      {head + "<x type=\"Blobby\"/></e57Root>", "unknown element type 'Blobby'"},
      {head +
           points(xyz + "<rowIndex type=\"Integer\" minimum=\"0\" "
                        "maximum=\"99999999999999999999\"/>") +
           "</e57Root>",
       "bit widths over 64"},
      {head + points(xyz + "<i type=\"Integer\" minimum=\"5\" maximum=\"1\"/>") + "</e57Root>",
       "minimum 5 exceeds maximum 1"},
      {head + points(xyz, "fileOffset=\"48\"") + "</e57Root>", "missing attribute recordCount"},
      {head + points(xyz, "fileOffset=\"-3\" recordCount=\"2\"") + "</e57Root>", "fileOffset '-3'"},
      {head + points("<cartesianX type=\"Float\" precision=\"half\"/>") + "</e57Root>",
       "precision 'half'"},
      {head + points("<v type=\"Vector\"/>") + "</e57Root>", "not Vector"},
      {head + points(xyz + "<s type=\"ScaledInteger\" scale=\"0\"/>") + "</e57Root>",
       "scale must be finite and non-zero"},
  };
  for (const Case& c : cases) {
    auto parsed = ParseE57Xml(c.xml, "doc.e57");
    if (c.expected.empty()) {
      EXPECT_TRUE(parsed.ok()) << c.xml << ": " << parsed.status().ToString();
      continue;
    }
    ASSERT_FALSE(parsed.ok()) << c.xml;
    EXPECT_EQ(parsed.status().code(), StatusCode::kBadInput) << parsed.status().ToString();
    EXPECT_NE(parsed.status().message().find("doc.e57: XML byte "), std::string::npos)
        << parsed.status().message();
    EXPECT_NE(parsed.status().message().find(c.expected), std::string::npos)
        << parsed.status().message();
  }
  // A codec other than the default bit-pack codec is valid E57 this build does not read.
  auto codec = ParseE57Xml(
      head +
          "<data3D type=\"Vector\"><vectorChild type=\"Structure\"><guid type=\"String\">s"
          "</guid><points type=\"CompressedVector\" fileOffset=\"48\" recordCount=\"1\">"
          "<prototype type=\"Structure\">" +
          xyz +
          "</prototype><codecs type=\"Vector\"><vectorChild type=\"Structure\"/></codecs>"
          "</points></vectorChild></data3D></e57Root>",
      "doc.e57");
  EXPECT_EQ(codec.status().code(), StatusCode::kUnsupported);
}

TEST(E57Vector, BitRunsStartingMidByteDecodeEveryWidth) {
  // Values of every width from 1 to 64 bits packed back to back, decoded from a run that starts
  // at each bit offset.
  for (unsigned bits = 1; bits <= 64; ++bits) {
    E57Field field;
    field.type = E57FieldType::kInteger;
    field.minimum = bits == 64 ? std::numeric_limits<std::int64_t>::min() : -3;
    field.bits = bits;
    const std::uint64_t mask = bits == 64 ? ~0ull : (1ull << bits) - 1;
    for (unsigned first_bit = 0; first_bit < 8; ++first_bit) {
      std::vector<std::uint64_t> stored(37);
      for (std::size_t i = 0; i < stored.size(); ++i)
        stored[i] = (0x9E3779B97F4A7C15ull * (i + 1) + bits) & mask;
      E57BitRun run;
      run.first_bit = first_bit;
      run.bytes.assign((first_bit + bits * stored.size() + 7) / 8 + 8, 0xA5);
      std::vector<bool> bitstream;
      for (unsigned b = 0; b < first_bit; ++b)
        bitstream.push_back(true);
      for (std::uint64_t v : stored)
        for (unsigned b = 0; b < bits; ++b)
          bitstream.push_back((v >> b) & 1);
      for (std::size_t b = 0; b < bitstream.size(); ++b) {
        auto& byte = run.bytes[b / 8];
        byte = static_cast<std::uint8_t>(bitstream[b] ? byte | (1u << (b % 8))
                                                      : byte & ~(1u << (b % 8)));
      }
      std::vector<std::int64_t> raw(stored.size());
      DecodeRawIntegers(field, run.view(), 0, stored.size(), raw.data());
      for (std::size_t i = 0; i < stored.size(); ++i)
        ASSERT_EQ(static_cast<std::uint64_t>(raw[i]),
                  stored[i] + static_cast<std::uint64_t>(field.minimum))
            << bits << " bits, first bit " << first_bit << ", value " << i;
    }
  }
}

TEST(E57Vector, RunsOfAnyLengthAcrossPacketsDecodeEveryRecord) {
  // rowIndex 0..999 (10 bits) and columnIndex 0..1999 (11 bits) over packets of 37 records, read
  // in runs that start and end at every bit offset and cross packet boundaries.
  TempDir dir;
  for (const bool uneven : {false, true}) {
    testing::E57TestScan scan;
    scan.rows = 1000;
    scan.columns = 2000;
    scan.intensity = false;
    scan.records = 20000;
    scan.packet_records = 37;
    scan.one_stream_per_packet = uneven;
    scan.point = [](std::uint64_t i) {
      testing::E57TestPoint p;
      p.a = static_cast<double>(i);
      p.row = static_cast<std::int64_t>(i % 1000);
      p.column = static_cast<std::int64_t>((i * 7919) % 2000);
      return p;
    };
    const std::string path = dir.Sub(uneven ? "uneven.e57" : "even.e57");
    testing::WriteE57File(path, {scan});
    auto file = OpenE57(path);
    ASSERT_TRUE(file);
    const E57Scan& s = file->document().scans[0];
    const std::vector<std::size_t> streams = {static_cast<std::size_t>(s.FieldIndex("columnIndex")),
                                              static_cast<std::size_t>(s.FieldIndex("cartesianX")),
                                              static_cast<std::size_t>(s.FieldIndex("rowIndex"))};
    for (const std::uint64_t run : {1ull, 7ull, 61ull, 333ull, 20000ull}) {
      auto reader = E57VectorReader::Open(file->pages(), s.points_offset, s.record_count,
                                          s.prototype, streams, "points");
      ASSERT_TRUE(reader.ok()) << reader.status().ToString();
      std::vector<E57BitRun> runs;
      for (std::uint64_t first = 0; first < scan.records; first += run) {
        const std::uint64_t n = std::min(run, scan.records - first);
        ASSERT_TRUE((*reader)->Read(n, runs).ok());
        std::vector<std::int64_t> columns(n), rows(n);
        std::vector<double> x(n);
        DecodeRawIntegers(s.prototype[streams[0]], runs[0].view(), 0, n, columns.data());
        DecodeField(s.prototype[streams[1]], runs[1].view(), 0, n, x.data());
        DecodeRawIntegers(s.prototype[streams[2]], runs[2].view(), 0, n, rows.data());
        for (std::uint64_t i = 0; i < n; ++i) {
          const std::uint64_t k = first + i;
          ASSERT_EQ(rows[i], static_cast<std::int64_t>(k % 1000))
              << "run " << run << " record " << k;
          ASSERT_EQ(columns[i], static_cast<std::int64_t>((k * 7919) % 2000))
              << "run " << run << " record " << k;
          ASSERT_EQ(x[i], static_cast<double>(static_cast<float>(k))) << "record " << k;
        }
      }
      EXPECT_EQ((*reader)->records_left(), 0u);
    }
  }
}

TEST(E57Reader, RealFilesDecodeToTheirDeclaredCountsBoundsAndHandCheckedPoints) {
  SKIP_WITHOUT_REAL_E57();
  for (const char* name : kFiles) {
    auto file = OpenE57(kE57 + "/" + name);
    ASSERT_TRUE(file);
    for (std::size_t s = 0; s < file->document().scans.size(); ++s) {
      const E57Scan& scan = file->document().scans[s];
      auto reader = E57File::OpenScan(file, s);
      ASSERT_TRUE(reader.ok()) << reader.status().ToString();
      EXPECT_EQ((*reader)->header().points, scan.record_count);
      EXPECT_TRUE((*reader)->header().sensor_frame);
      EXPECT_NE((*reader)->header().lattice, Lattice::kIndexed) << name;
      auto points = ReadAll(**reader);
      ASSERT_TRUE(points.ok()) << name << ": " << points.status().ToString();
      EXPECT_EQ(points->records, scan.record_count) << name;
      EXPECT_EQ(points->invalid, 0u) << name;
      // Every point within the declared cartesian bounds (which these files give in the scan's
      // own frame, except the translated one, whose bounds are in the world frame).
      if (!scan.cartesian_bounds) continue;
      const auto& b = *scan.cartesian_bounds;
      const auto& t = scan.translation;
      for (const auto& p : points->xyz)
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(p[static_cast<std::size_t>(k)] + t[static_cast<std::size_t>(k)],
                    b[static_cast<std::size_t>(2 * k)] - 1e-6)
              << name;
          EXPECT_LE(p[static_cast<std::size_t>(k)] + t[static_cast<std::size_t>(k)],
                    b[static_cast<std::size_t>(2 * k + 1)] + 1e-6)
              << name;
        }
    }
  }
  // Values decoded by hand from the bytes (Python over the page payloads): the first and last
  // bunny points; the double and the 32-bit scaled-integer files hold the same points.
  for (const char* name : {"bunnyDouble.e57", "bunnyInt32.e57"}) {
    auto reader = E57File::OpenScan(OpenE57(kE57 + "/" + name), 0);
    ASSERT_TRUE(reader.ok());
    auto points = ReadAll(**reader, 1000);  // 1000-byte chunks end mid-record for 1-bit fields
    ASSERT_TRUE(points.ok()) << points.status().ToString();
    ASSERT_EQ(points->xyz.size(), 30571u);
    EXPECT_NEAR(points->xyz[0][0], -0.070630, 1e-12) << name;
    EXPECT_NEAR(points->xyz[0][1], 0.040150, 1e-12) << name;
    EXPECT_NEAR(points->xyz[0][2], 0.001226, 1e-12) << name;
    EXPECT_NEAR(points->xyz[30570][0], -0.037829, 1e-12) << name;
    EXPECT_NEAR(points->xyz[30570][1], 0.127940, 1e-12) << name;
    EXPECT_NEAR(points->xyz[30570][2], 0.004474, 1e-12) << name;
  }
  {
    // A_B's second scan: single floats, intensity scaled by intensityLimits 0..257.896.
    auto reader = E57File::OpenScan(OpenE57(kE57 + "/A_B.e57"), 1);
    ASSERT_TRUE(reader.ok());
    auto points = ReadAll(**reader);
    ASSERT_TRUE(points.ok());
    ASSERT_EQ(points->xyz.size(), 4u);
    EXPECT_FLOAT_EQ(static_cast<float>(points->xyz[3][0]), -44.95220184326172f);
    EXPECT_FLOAT_EQ(static_cast<float>(points->xyz[3][2]), -0.607699990272522f);
    EXPECT_FLOAT_EQ(points->intensity[3], 1.0f);
    EXPECT_NEAR(points->intensity[2], 3.534881591796875 / 257.8960266113281, 1e-6);
    ASSERT_EQ(points->rgb.size(), 4u);
    EXPECT_EQ(points->rgb[0], (std::array<std::uint8_t, 3>{0, 255, 0}));
  }
  {
    // ColourRepresentation: 10-bit scaled integers, 16-bit colour without colorLimits.
    auto reader = E57File::OpenScan(OpenE57(kE57 + "/ColourRepresentation.e57"), 0);
    ASSERT_TRUE(reader.ok());
    auto points = ReadAll(**reader, 7);
    ASSERT_TRUE(points.ok());
    ASSERT_EQ(points->xyz.size(), 153u);
    EXPECT_NEAR(points->xyz[1][0], -0.5, 1e-12);
    EXPECT_NEAR(points->xyz[1][1], 0.169, 1e-12);
    EXPECT_NEAR(points->xyz[1][2], 0.485, 1e-12);
    EXPECT_NEAR(points->xyz[152][0], 0.386, 1e-12);
    EXPECT_EQ(points->rgb[152], (std::array<std::uint8_t, 3>{254, 0, 0}));  // 65280 / 257
  }
}

TEST(E57Reader, RecordCountBeyondTheDataIsRefused) {
  SKIP_WITHOUT_REAL_E57();
  TempDir dir;
  // Patch the declared record count in the XML (same length, so the pages stay in place) and
  // recompute the checksums of the pages it lies in.
  std::string bytes = ReadBytes(kE57 + "/bunnyInt32.e57");
  const std::string from = "recordCount=\"30571\"", to = "recordCount=\"90571\"";
  const std::size_t at = bytes.find(from);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(at / 1024, (at + from.size()) / 1024) << "the attribute straddles a page";
  bytes.replace(at, from.size(), to);
  const std::size_t page = at / 1024 * 1024;
  const std::uint32_t crc =
      Crc32c({reinterpret_cast<const std::uint8_t*>(bytes.data() + page), 1020});
  for (int i = 0; i < 4; ++i)
    bytes[page + 1020 + static_cast<std::size_t>(i)] = static_cast<char>(crc >> (24 - 8 * i));
  WriteBytes(dir.Sub("more.e57"), bytes);
  // Refused when the scan is opened: 90571 records of 97 bits cannot fit the section, and
  // nothing is read (an index-only pass over 0-bit fields would otherwise run through any count).
  auto reader = E57File::OpenScan(OpenE57(dir.Sub("more.e57")), 0);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kBadInput);
  EXPECT_NE(reader.status().message().find("more.e57: byte "), std::string::npos)
      << reader.status().message();
  EXPECT_NE(reader.status().message().find("data3D/0 points declares 90571 records"),
            std::string::npos)
      << reader.status().message();
}

TEST(E57Reader, ConstantCoordinatesCannotClaimRecordsThatNoDataBounds) {
  // Integer coordinates with minimum = maximum take no bytes: any record count, a billion as well
  // as these ten, would "decode" from nothing, so such a scan is refused.
  TempDir dir;
  testing::E57TestScan scan;
  scan.coordinates = testing::E57Coordinates::kScaledInteger;
  scan.raw_limit = 0;
  scan.intensity = false;
  scan.records = 10;
  scan.point = [](std::uint64_t) { return testing::E57TestPoint{}; };
  testing::WriteE57File(dir.Sub("constant.e57"), {scan});
  auto reader = E57File::OpenScan(OpenE57(dir.Sub("constant.e57")), 0);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kBadInput);
  EXPECT_NE(reader.status().message().find("constant.e57: XML byte "), std::string::npos);
  EXPECT_NE(reader.status().message().find("all coordinates are constant integers"),
            std::string::npos)
      << reader.status().message();
}

TEST(E57Reader, LatticeFarLargerThanItsRecordsIsRefused) {
  // indexBounds of 4096 × 4096 cells for 10 records: a tiny file that would cost 16.7 M cells of
  // bands. Refused when opened, naming the file.
  TempDir dir;
  testing::E57TestScan scan;
  scan.rows = 4096;
  scan.columns = 4096;
  scan.records = 10;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    p.a = 1.0 + static_cast<double>(i);
    p.row = static_cast<std::int64_t>(i);
    p.column = static_cast<std::int64_t>(i);
    return p;
  };
  testing::WriteE57File(dir.Sub("sparse.e57"), {scan});
  auto reader = E57File::OpenScan(OpenE57(dir.Sub("sparse.e57")), 0);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kBadInput);
  EXPECT_NE(reader.status().message().find("sparse.e57: XML byte "), std::string::npos)
      << reader.status().message();
  EXPECT_NE(reader.status().message().find("4096 x 4096 cells for 10 records"), std::string::npos)
      << reader.status().message();
  // A lattice of about a record per cell opens.
  scan.rows = 4;
  scan.columns = 3;
  scan.records = 12;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    p.a = 1.0 + static_cast<double>(i);
    p.row = static_cast<std::int64_t>(i % 4);
    p.column = static_cast<std::int64_t>(i / 4);
    return p;
  };
  testing::WriteE57File(dir.Sub("dense.e57"), {scan});
  EXPECT_TRUE(E57File::OpenScan(OpenE57(dir.Sub("dense.e57")), 0).ok());
}

}  // namespace
}  // namespace asbuilt
