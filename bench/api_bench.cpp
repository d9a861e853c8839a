// asbuilt_bench_api ARCHIVE [--ingest FILE.ptx] [--rounds N] [--boxes N] [--json OUT]: the query
// server against the in-process API on the same archive, in the same run.
//
// The server runs in a child process (this binary re-executed with --serve, the engine's
// RunServer on 127.0.0.1), as `asbuilt serve` does; clients are asbuilt_client in threads.
//   tiles     every point tile of every scan, raw (stored blobs) and decoded, to 1 and to 4
//             clients at once: tiles/s and MB/s against reading the same tiles in-process
//             (a snapshot, the blob copied out; decoded: DecodePointTile) on as many threads;
//   points    points-in-box latency p50/p99 over random 2 m boxes around stored points, server
//             against QueryPointsInBox in-process;
//   ingest    (with --ingest) the raw tile stream and the box queries again while an ingest of
//             FILE writes new scans into the served archive.
// Rounds alternate baseline and server; the best round of each is kept.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "engine/api/client.hpp"
#include "engine/api/server.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/points/point_query.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"

namespace {

using namespace asbuilt;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// ------------------------------------------------------------------ the server process

// The ingest of the "under ingest" phase, in a process of its own: LMDB allows one environment
// per archive and process, and this one holds the archive open for the in-process baseline.
int IngestInto(const std::string& archive, const std::string& file) {
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  const auto report = Ingest(options, nullptr);
  if (!report.ok()) std::fprintf(stderr, "ingest: %s\n", report.status().ToString().c_str());
  return report.ok() ? 0 : 2;
}

int Serve(const std::string& archive) {
  api::ServerOptions options;
  options.archive = archive;
  options.listen = "127.0.0.1:0";
  options.version = "bench";
  options.quiet = true;
  options.threads = 2;
  if (const char* chunk = std::getenv("ASBUILT_BENCH_CHUNK"))
    options.limits.stream_chunk_bytes = std::strtoull(chunk, nullptr, 10);
  const Status status = api::RunServer(options, {}, {}, [](const std::string& address) {
    std::printf("listening on %s\n", address.c_str());
    std::fflush(stdout);
  });
  if (!status.ok()) std::fprintf(stderr, "server: %s\n", status.ToString().c_str());
  return status.ok() ? 0 : 3;
}

class ServerChild {
 public:
  ServerChild(const char* self, const std::string& archive) {
    int out[2];
    if (pipe2(out, O_CLOEXEC) != 0) return;
    std::vector<std::string> argv{self, "--serve", archive};
    std::vector<char*> args;
    for (std::string& a : argv)
      args.push_back(a.data());
    args.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      dup2(out[1], 1);
      execv(args[0], args.data());
      _exit(127);
    }
    close(out[1]);
    std::string line;
    char buffer[256];
    pollfd p{out[0], POLLIN, 0};
    while (line.find('\n') == std::string::npos && poll(&p, 1, 20000) > 0) {
      const ssize_t n = read(out[0], buffer, sizeof buffer);
      if (n <= 0) break;
      line.append(buffer, static_cast<std::size_t>(n));
    }
    close(out[0]);
    const std::size_t at = line.find("listening on ");
    if (at != std::string::npos)
      address_ = line.substr(at + 13, line.find_first_of(" \n", at + 13) - at - 13);
  }
  ~ServerChild() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  const std::string& address() const { return address_; }

 private:
  pid_t pid_ = -1;
  std::string address_;
};

// ------------------------------------------------------------------ measurements

struct Rate {
  double seconds = 1e300;
  std::uint64_t tiles = 0, bytes = 0;
  double TilesPerSecond() const { return tiles / seconds; }
  double MegabytesPerSecond() const { return bytes / seconds / 1e6; }
};

void KeepBest(Rate& best, const Rate& round) {
  if (round.tiles > 0 && round.seconds < best.seconds) best = round;
}

struct Key {
  std::uint32_t scan;
  std::uint16_t row, col;
};

std::vector<Key> PointTileKeys(const TileStore& store) {
  std::vector<Key> keys;
  const ReadSnapshot snapshot = store.Snapshot().value();
  for (const ScanInfo& scan : ReadScans(snapshot).value()) {
    const TileGrid grid =
        TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps).value();
    for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
      for (std::uint16_t col = 0; col < grid.tile_cols(); ++col)
        if (snapshot.Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, row, col})).value())
          keys.push_back({scan.id, row, col});
  }
  return keys;
}

// In-process: `clients` threads each read every tile from a snapshot of their own (the blob
// copied out, or decoded); bytes counted as the server counts them (blob, or decoded columns).
Rate InProcess(const TileStore& store, const std::vector<Key>& keys, bool decoded, int clients) {
  std::atomic<std::uint64_t> tiles{0}, bytes{0};
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&] {
      const ReadSnapshot snapshot = store.Snapshot().value();
      std::uint64_t n = 0, b = 0;
      for (const Key& key : keys) {
        const auto blob =
            snapshot.Get(Db::kTiles, EncodeTileKey({key.scan, kPointsLayer, key.row, key.col}))
                .value();
        if (decoded) {
          const PointTile tile = DecodePointTile(*blob).value();
          b += tile.size() * 19 + tile.rgb.size() + tile.range.size() * 4;
        } else {
          const std::vector<std::uint8_t> copy(blob->begin(), blob->end());
          b += copy.size();
        }
        ++n;
      }
      tiles += n;
      bytes += b;
    });
  for (std::thread& t : threads)
    t.join();
  return {Since(start), tiles.load(), bytes.load()};
}

// Through the server: `clients` connections each stream every scan's tiles.
Rate Served(const std::string& address, const std::vector<std::uint32_t>& scans, bool decoded,
            int clients) {
  std::atomic<std::uint64_t> tiles{0}, bytes{0};
  std::atomic<bool> failed{false};
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      try {
        client::Client connection(address);
        for (std::uint32_t scan : scans) {
          client::TileQuery query;
          query.scan = std::to_string(scan);
          query.form = decoded ? client::TileForm::kDecoded : client::TileForm::kRaw;
          const auto summary = connection.Tiles(query, [](client::Tile&&) {});
          tiles += summary.tiles;
          bytes += summary.bytes;
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "client %d: %s\n", c, e.what());
        failed = true;
      }
    });
  for (std::thread& t : threads)
    t.join();
  if (failed) return {};
  return {Since(start), tiles.load(), bytes.load()};
}

struct Latency {
  double p50_ms = 0, p99_ms = 0;
  std::uint64_t points = 0;
};

Latency Percentiles(std::vector<double> seconds, std::uint64_t points) {
  std::sort(seconds.begin(), seconds.end());
  const auto at = [&](double q) {
    return seconds[std::min(seconds.size() - 1, static_cast<std::size_t>(q * seconds.size()))];
  };
  return {at(0.5) * 1e3, at(0.99) * 1e3, points};
}

// Random 2 m boxes centred on stored points (so most hold points), world frame.
std::vector<WorldBox> Boxes(const TileStore& store, const std::vector<Key>& keys, int count) {
  std::mt19937 rng(17);
  std::vector<WorldBox> boxes;
  const ReadSnapshot snapshot = store.Snapshot().value();
  const std::vector<ScanInfo> scans = ReadScans(snapshot).value();
  while (static_cast<int>(boxes.size()) < count) {
    const Key& key = keys[rng() % keys.size()];
    const auto blob =
        snapshot.Get(Db::kTiles, EncodeTileKey({key.scan, kPointsLayer, key.row, key.col})).value();
    const PointTile tile = DecodePointTile(*blob).value();
    if (tile.size() == 0) continue;
    const ScanInfo& scan = *std::find_if(scans.begin(), scans.end(),
                                         [&](const ScanInfo& s) { return s.id == key.scan; });
    const Vec3 c = ToWorld(scan, tile.Position(rng() % tile.size()));
    boxes.push_back({{c[0] - 1, c[1] - 1, c[2] - 1}, {c[0] + 1, c[1] + 1, c[2] + 1}});
  }
  return boxes;
}

Latency BoxesInProcess(const TileStore& store, const std::vector<WorldBox>& boxes) {
  std::vector<double> seconds;
  std::uint64_t points = 0;
  for (const WorldBox& box : boxes) {
    PointQuery query;
    query.box = box;
    const auto start = Clock::now();
    const auto result = QueryPointsInBox(store, query);
    seconds.push_back(Since(start));
    if (result.ok()) points += result->points();
  }
  return Percentiles(seconds, points);
}

Latency BoxesServed(const std::string& address, const std::vector<WorldBox>& boxes) {
  client::Client connection(address);
  std::vector<double> seconds;
  std::uint64_t points = 0;
  for (const WorldBox& box : boxes) {
    client::PointQuery query;
    query.box = {box.min, box.max};
    const auto start = Clock::now();
    const client::PointSet set = connection.Points(query);
    seconds.push_back(Since(start));
    for (const auto& s : set.scans)
      points += s.x.size();
  }
  return Percentiles(seconds, points);
}

nlohmann::json RateJson(const Rate& r) {
  return {{"tiles_per_s", r.TilesPerSecond()},
          {"mb_per_s", r.MegabytesPerSecond()},
          {"tiles", r.tiles},
          {"seconds", r.seconds}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "--serve") return Serve(argv[2]);
  if (argc >= 4 && std::string(argv[1]) == "--ingest-into") return IngestInto(argv[2], argv[3]);
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s ARCHIVE [--ingest FILE.ptx] [--rounds N] [--boxes N] [--json OUT]\n",
                 argv[0]);
    return 1;
  }
  const std::string archive = argv[1];
  std::string ingest_file, json_path;
  int rounds = 3, box_count = 200;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--ingest") ingest_file = argv[i + 1];
    if (flag == "--rounds") rounds = std::atoi(argv[i + 1]);
    if (flag == "--boxes") box_count = std::atoi(argv[i + 1]);
    if (flag == "--json") json_path = argv[i + 1];
  }
  StoreOptions read_only;
  read_only.read_only = true;
  auto opened = OpenArchive(archive, read_only);
  if (!opened.ok()) {
    std::fprintf(stderr, "%s\n", opened.status().ToString().c_str());
    return 2;
  }
  std::unique_ptr<TileStore> store = std::move(opened).value();
  const std::vector<Key> keys = PointTileKeys(*store);
  std::vector<std::uint32_t> scans;
  for (const ScanInfo& scan : ReadScans(*store).value())
    scans.push_back(scan.id);
  ServerChild server(argv[0], archive);
  if (server.address().empty()) {
    std::fprintf(stderr, "the server did not start\n");
    return 3;
  }
  std::printf("archive %s: %zu scans, %zu point tiles; server %s; %d rounds\n", archive.c_str(),
              scans.size(), keys.size(), server.address().c_str(), rounds);
  nlohmann::json out;
  out["archive"] = archive;
  out["point_tiles"] = keys.size();
  for (const bool decoded : {false, true}) {
    for (const int clients : {1, 4}) {
      Rate local, served;
      for (int round = 0; round < rounds; ++round) {
        KeepBest(local, InProcess(*store, keys, decoded, clients));
        KeepBest(served, Served(server.address(), scans, decoded, clients));
      }
      const std::string name =
          std::string(decoded ? "decoded" : "raw") + "_" + std::to_string(clients) + "_clients";
      std::printf(
          "tiles %-7s %d client(s): server %8.0f tiles/s %7.1f MB/s | in-process %8.0f tiles/s "
          "%7.1f MB/s | ratio %.2f\n",
          decoded ? "decoded" : "raw", clients, served.TilesPerSecond(),
          served.MegabytesPerSecond(), local.TilesPerSecond(), local.MegabytesPerSecond(),
          served.TilesPerSecond() / local.TilesPerSecond());
      out[name] = {{"server", RateJson(served)},
                   {"in_process", RateJson(local)},
                   {"ratio", served.TilesPerSecond() / local.TilesPerSecond()}};
    }
  }
  const std::vector<WorldBox> boxes = Boxes(*store, keys, box_count);
  const Latency local = BoxesInProcess(*store, boxes);
  const Latency served = BoxesServed(server.address(), boxes);
  std::printf(
      "points in 2 m boxes (%d, %llu points): server p50 %.2f ms p99 %.2f ms | in-process p50 "
      "%.2f ms p99 %.2f ms | p50 ratio %.2f\n",
      box_count, static_cast<unsigned long long>(served.points), served.p50_ms, served.p99_ms,
      local.p50_ms, local.p99_ms, served.p50_ms / local.p50_ms);
  out["points"] = {{"boxes", box_count},
                   {"server", {{"p50_ms", served.p50_ms}, {"p99_ms", served.p99_ms}}},
                   {"in_process", {{"p50_ms", local.p50_ms}, {"p99_ms", local.p99_ms}}}};
  if (!ingest_file.empty()) {
    // The ingest writes new scans into the served archive while a client streams the scans that
    // were there and another queries boxes.
    std::atomic<bool> done{false};
    bool ingest_ok = false;
    double ingest_seconds = 0;
    std::thread writer([&] {
      const auto start = Clock::now();
      const pid_t pid = fork();
      if (pid == 0) {
        execl(argv[0], argv[0], "--ingest-into", archive.c_str(), ingest_file.c_str(), nullptr);
        _exit(127);
      }
      int status = 0;
      waitpid(pid, &status, 0);
      ingest_seconds = Since(start);
      ingest_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      done = true;
    });
    // Streams while the ingest runs, then as many alone: medians of each.
    std::vector<double> during, alone;
    std::vector<double> latencies;
    std::thread boxer([&] {
      client::Client connection(server.address());
      std::size_t i = 0;
      while (!done) {
        client::PointQuery query;
        query.box = {boxes[i % boxes.size()].min, boxes[i % boxes.size()].max};
        const auto start = Clock::now();
        connection.Points(query);
        latencies.push_back(Since(start));
        ++i;
      }
    });
    while (!done)
      during.push_back(Served(server.address(), scans, false, 1).TilesPerSecond());
    writer.join();
    boxer.join();
    if (!ingest_ok) return 2;
    while (alone.size() < std::max<std::size_t>(during.size(), 3))
      alone.push_back(Served(server.address(), scans, false, 1).TilesPerSecond());
    const auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const Latency under = latencies.empty() ? Latency{} : Percentiles(latencies, 0);
    const double ratio = median(during) / median(alone);
    std::printf(
        "under ingest (%.1f s): raw stream median %8.0f tiles/s over %zu streams, alone %8.0f "
        "(ratio %.2f); boxes p50 %.2f ms p99 %.2f ms over %zu queries\n",
        ingest_seconds, median(during), during.size(), median(alone), ratio, under.p50_ms,
        under.p99_ms, latencies.size());
    out["under_ingest"] = {
        {"ingest_seconds", ingest_seconds},   {"raw_1_client_tiles_per_s", median(during)},
        {"alone_tiles_per_s", median(alone)}, {"ratio", ratio},
        {"streams", during.size()},           {"boxes_p50_ms", under.p50_ms},
        {"boxes_p99_ms", under.p99_ms},       {"box_queries", latencies.size()}};
  }
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return 0;
}
