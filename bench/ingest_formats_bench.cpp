// asbuilt_bench_ingest_formats [--columns C] [--rows R] [--threads N] [--dir DIR] [--keep]:
// points/s of E57 and LAS ingest against reading the same file to /dev/null, in the same run.
//
// No large real E57 exists, so the run writes its inputs first (into DIR, default a fresh
// directory under /tmp; --keep leaves them): a structured E57 scan of C × R points (default
// 5000 × 4000 = 20 M) of a closed room seen from its centre, column by column as terrestrial
// scanners write them — single-float cartesian x y z, 12-bit intensity with intensityLimits,
// cartesianInvalidState, rowIndex / columnIndex — and a LAS 1.2 point format 1 file of the same
// returned points (0.1 mm scale). Phases, each in a forked child so its peak RSS is its own, the
// files read once beforehand so every phase sees them in the page cache:
//   read:   the file to /dev/null in 1 MiB blocks (the baseline);
//   decode: one pass of the reader alone (pages, CRC, packets, bit unpacking; no store);
//   ingest: asbuilt ingest into a fresh archive (--memory 1G, tile 64, the given threads).
// Prints one JSON line per phase and one with the ratios ingest / read in points/s.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "bench/child_phase.hpp"
#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/formats/las_format.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "tests/support/e57_writer.hpp"

namespace {

using namespace asbuilt;

using bench::Phase;
using bench::ReadToDevNull;
using bench::RunChild;

// The room: scanner at the origin inside [-10, 10] × [-7, 8] × [-1.5, 2.5] m.
struct Room {
  std::uint32_t columns, rows;
  // Direction of cell (c, r): azimuth over a full turn, elevation +60° .. −60°.
  void Direction(std::uint32_t c, std::uint32_t r, double d[3]) const {
    const double azimuth = 2 * std::numbers::pi * (c + 0.5) / columns;
    const double elevation = (60.0 - 120.0 * (r + 0.5) / rows) * std::numbers::pi / 180;
    d[0] = std::cos(elevation) * std::cos(azimuth);
    d[1] = std::cos(elevation) * std::sin(azimuth);
    d[2] = std::sin(elevation);
  }
  testing::E57TestPoint At(std::uint32_t c, std::uint32_t r) const {
    double d[3];
    Direction(c, r, d);
    const double lo[3] = {-10, -7, -1.5}, hi[3] = {10, 8, 2.5};
    double t = 1e30;
    for (int k = 0; k < 3; ++k)
      if (d[k] != 0) t = std::min(t, ((d[k] > 0 ? hi[k] : lo[k])) / d[k]);
    // A little deterministic texture in the range, as a real surface has.
    t += 0.002 * std::sin(0.37 * c) * std::cos(0.23 * r);
    testing::E57TestPoint p;
    p.a = t * d[0];
    p.b = t * d[1];
    p.c = t * d[2];
    p.intensity = (c * 7 + r * 13) % 4096;
    p.row = r;
    p.column = c;
    p.invalid = (c * 31 + r * 17) % 97 == 0 ? 2 : 0;  // ~1 % no return
    return p;
  }
};

void WriteLas(const std::string& path, const Room& room) {
  std::vector<std::uint8_t> header(227, 0);
  auto put = [&](std::size_t at, const void* v, std::size_t n) { std::memcpy(&header[at], v, n); };
  std::memcpy(header.data(), "LASF", 4);
  header[24] = 1;
  header[25] = 2;
  const std::uint16_t header_size = 227, length = 28;
  const std::uint32_t offset = 227;
  put(94, &header_size, 2);
  put(96, &offset, 4);
  header[104] = 1;
  put(105, &length, 2);
  std::uint32_t count = 0;
  const double scale = 1e-4, zero = 0;
  const double bounds[6] = {10, -10, 8, -7, 2.5, -1.5};
  for (int k = 0; k < 3; ++k) {
    put(131 + 8 * static_cast<std::size_t>(k), &scale, 8);
    put(155 + 8 * static_cast<std::size_t>(k), &zero, 8);
  }
  for (int i = 0; i < 6; ++i)
    put(179 + 8 * static_cast<std::size_t>(i), &bounds[i], 8);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(header.data()), 227);
  std::vector<char> block;
  for (std::uint32_t c = 0; c < room.columns; ++c)
    for (std::uint32_t r = 0; r < room.rows; ++r) {
      const testing::E57TestPoint p = room.At(c, r);
      if (p.invalid) continue;
      char record[28] = {};
      const std::int32_t xyz[3] = {static_cast<std::int32_t>(std::lround(p.a / scale)),
                                   static_cast<std::int32_t>(std::lround(p.b / scale)),
                                   static_cast<std::int32_t>(std::lround(p.c / scale))};
      std::memcpy(record, xyz, 12);
      const auto intensity = static_cast<std::uint16_t>(p.intensity * 16);
      std::memcpy(record + 12, &intensity, 2);
      const double time = c * 1e-3 + r * 1e-7;
      std::memcpy(record + 20, &time, 8);
      block.insert(block.end(), record, record + 28);
      ++count;
      if (block.size() >= (4u << 20)) {
        out.write(block.data(), static_cast<std::streamsize>(block.size()));
        block.clear();
      }
    }
  out.write(block.data(), static_cast<std::streamsize>(block.size()));
  out.seekp(107);
  out.write(reinterpret_cast<const char*>(&count), 4);
}

long long Decode(PointReader& reader, unsigned threads) {
  PassOptions pass;
  pass.threads = threads;
  long long points = 0;
  const Status status = ForEachBatch(reader, pass, nullptr, [&](PointBatch& b) {
    for (std::size_t i = 0; i < b.size(); ++i)
      points += b.valid[i];
    return Status::Ok();
  });
  return status.ok() ? points : -1;
}

long long IngestFile(const std::string& archive, const std::string& file, unsigned threads) {
  std::filesystem::remove_all(archive);
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.threads = threads;
  options.memory_bytes = 1ull << 30;
  options.tile_size = 64;
  options.progress = ProgressMode::kNone;
  auto report = Ingest(options, nullptr);
  if (!report.ok()) {
    std::fprintf(stderr, "ingest %s: %s\n", file.c_str(), report.status().ToString().c_str());
    return -1;
  }
  long long points = 0;
  for (const auto& f : report->files)
    points += static_cast<long long>(f.points);
  return points;
}

void Print(const char* format, const char* phase, const Phase& p, double points, double bytes) {
  std::printf(
      "{\"format\": \"%s\", \"phase\": \"%s\", \"seconds\": %.3f, \"points\": %.0f, "
      "\"mpoints_per_s\": %.2f, \"mb_per_s\": %.1f, \"peak_rss_mib\": %.1f, \"ok\": %s}\n",
      format, phase, p.seconds, points, points / p.seconds / 1e6, bytes / p.seconds / 1e6,
      p.peak_rss_kib / 1024.0, p.items >= 0 ? "true" : "false");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t columns = 5000, rows = 4000;
  unsigned threads = 2;
  std::string dir;
  bool keep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (arg == "--columns")
      columns = static_cast<std::uint32_t>(std::stoul(next()));
    else if (arg == "--rows")
      rows = static_cast<std::uint32_t>(std::stoul(next()));
    else if (arg == "--threads")
      threads = static_cast<unsigned>(std::stoul(next()));
    else if (arg == "--dir")
      dir = next();
    else if (arg == "--keep")
      keep = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--columns C] [--rows R] [--threads N] [--dir DIR] [--keep]\n",
                   argv[0]);
      return 1;
    }
  }
  if (dir.empty()) dir = "/tmp/asbuilt-bench-ingest-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const Room room{columns, rows};
  const std::string e57 = dir + "/room.e57", las = dir + "/room.las";
  const auto started = std::chrono::steady_clock::now();
  if (!std::filesystem::exists(e57)) {
    testing::E57TestScan scan;
    scan.name = "room";
    scan.rows = rows;
    scan.columns = columns;
    scan.invalid_state = true;
    scan.records = std::uint64_t{columns} * rows;
    scan.point = [&room, rows](std::uint64_t i) {
      return room.At(static_cast<std::uint32_t>(i / rows), static_cast<std::uint32_t>(i % rows));
    };
    testing::WriteE57File(e57, {scan});
  }
  if (!std::filesystem::exists(las)) WriteLas(las, room);
  std::fprintf(stderr, "inputs written in %.1f s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());

  struct Input {
    const char* format;
    std::string path;
  };
  for (const Input& input : {Input{"e57", e57}, Input{"las", las}}) {
    const double bytes = static_cast<double>(std::filesystem::file_size(input.path));
    (void)ReadToDevNull(input.path);  // into the page cache
    const Phase read = RunChild([&] { return ReadToDevNull(input.path); });
    const Phase decode = RunChild([&]() -> long long {
      std::unique_ptr<PointReader> reader;
      if (input.format == std::string("e57")) {
        auto file = E57File::Open(input.path, input.path, 256u << 20);
        if (!file.ok()) return -1;
        auto opened = E57File::OpenScan(*file, 0);
        if (!opened.ok()) return -1;
        reader = std::move(opened).value();
      } else {
        auto opened = OpenLasReader(input.path, input.path);
        if (!opened.ok()) return -1;
        reader = std::move(opened).value();
      }
      return Decode(*reader, threads);
    });
    const Phase ingest =
        RunChild([&] { return IngestFile(dir + "/archive", input.path, threads); });
    const double points = static_cast<double>(decode.items);
    Print(input.format, "read", read, points, bytes);
    Print(input.format, "decode", decode, points, bytes);
    Print(input.format, "ingest", ingest, static_cast<double>(ingest.items), bytes);
    std::printf(
        "{\"format\": \"%s\", \"file_mb\": %.1f, \"threads\": %u, \"ingest_over_read\": %.2f, "
        "\"decode_over_read\": %.2f}\n",
        input.format, bytes / 1e6, threads, ingest.seconds / read.seconds,
        decode.seconds / read.seconds);
    std::filesystem::remove_all(dir + "/archive");
  }
  if (!keep) std::filesystem::remove_all(dir);
  return 0;
}
