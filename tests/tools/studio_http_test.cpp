// `asbuilt studio` over HTTP as the page calls it (cpp-httplib's client, no curl), on a simulated
// pipe rack (tools/studio/web/test/pipe_rack.json: two NPS 8 lines and an elbow, a riser): writes
// need the token (401 without, 403 wrong or read-only), oversized and malformed bodies are refused
// with a message, a flood is cut by the call limit, and every answer equals what the CLI writes
// or prints — the image's and a tile's bytes, a pick, a fit, the features from-fit, connect and
// copy make, undo, and the STEP export.
#include <gtest/gtest.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <httplib.h>
#pragma GCC diagnostic pop

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <set>
#include <thread>

#include "index/projection.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using nlohmann::json;
using testing::Cli;
using testing::ServerProcess;
using testing::TempDir;

constexpr const char* kToken = "studio-token-of-sixteen-bytes";
constexpr double kDegree = std::numbers::pi / 180;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The STEP header's time stamp is the one thing two exports of one model differ by.
std::string WithoutTimeStamp(std::string step) {
  return std::regex_replace(step, std::regex(R"(FILE_NAME\('([^']*)','[^']*')"),
                            "FILE_NAME('$1','')");
}

// The web-map pixel of zoom 3 (the 1440-column scan's pyramid zoom) seen towards a direction.
PixelPos WebPixel(double azimuth_deg, double zenith_deg) {
  return web_map::PixelAt(3, {azimuth_deg * kDegree, zenith_deg * kDegree});
}

// The seed rectangle of a fit between two directions, as the page sends it.
std::string SeedQuery(double az0, double zen0, double az1, double zen1) {
  const PixelPos a = WebPixel(az0, zen0), b = WebPixel(az1, zen1);
  return "/api/fit?scan=0&zoom=3&x0=" + std::to_string(a.x) + "&y0=" + std::to_string(a.y) +
         "&x1=" + std::to_string(b.x) + "&y1=" + std::to_string(b.y);
}

class StudioHttp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto made =
        testing::SimulateScan(*dir_, {.scene = ASBUILT_STUDIO_SCENE, .visitors = {"normals"}});
    ASSERT_EQ(made.exit_code, 0) << made.err;
    std::ofstream(dir_->Sub("token")) << kToken << "\n";
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  std::unique_ptr<ServerProcess> Studio(const std::string& archive, bool writable,
                                        std::vector<std::string> more = {}) {
    std::vector<std::string> argv{ASBUILT_CLI, "studio", archive, "--listen", "127.0.0.1:0"};
    if (writable) argv.insert(argv.end(), {"--writable", "--token-file", dir_->Sub("token")});
    argv.insert(argv.end(), more.begin(), more.end());
    return std::make_unique<ServerProcess>(argv, dir_->Sub("studio.err"));
  }
  static std::unique_ptr<httplib::Client> Client(const ServerProcess& server) {
    const std::string& address = server.address();
    const auto colon = address.rfind(':');
    auto client = std::make_unique<httplib::Client>(address.substr(0, colon),
                                                    std::stoi(address.substr(colon + 1)));
    client->set_read_timeout(120, 0);
    return client;
  }
  static httplib::Headers Bearer(const std::string& token) {
    return {{"Authorization", "Bearer " + token}};
  }
  // A copy of the simulated archive, for a test that writes.
  std::string CopyArchive(const std::string& name) {
    std::filesystem::copy(dir_->Sub("a"), dir_->Sub(name),
                          std::filesystem::copy_options::recursive);
    return dir_->Sub(name);
  }

  static TempDir* dir_;
};

TempDir* StudioHttp::dir_ = nullptr;

TEST_F(StudioHttp, WritesNeedTheTokenAndAReadOnlyStudioRefusesThemAll) {
  auto writable = Studio(CopyArchive("tokens"), true);
  auto client = Client(*writable);
  for (const std::string path : {"/api/model/undo", "/api/model/copy", "/api/no-such-call"}) {
    for (const std::string method : {"POST", "PUT", "PATCH", "DELETE"}) {
      const auto send = [&](const httplib::Headers& headers) {
        if (method == "POST") return client->Post(path.c_str(), headers, "{}", "application/json");
        if (method == "PUT") return client->Put(path.c_str(), headers, "{}", "application/json");
        if (method == "PATCH")
          return client->Patch(path.c_str(), headers, "{}", "application/json");
        return client->Delete(path.c_str(), headers, "{}", "application/json");
      };
      const auto none = send({});
      ASSERT_TRUE(none) << method << " " << path;
      EXPECT_EQ(none->status, 401) << method << " " << path;
      EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
      EXPECT_NE(none->body.find("Authorization: Bearer"), std::string::npos) << none->body;
      const auto wrong = send(Bearer("not-the-token-of-this-studio"));
      EXPECT_EQ(wrong->status, 403) << method << " " << path;
      EXPECT_NE(wrong->body.find("wrong token"), std::string::npos) << wrong->body;
    }
  }
  // With the token: the API answers (nothing to undo yet is its own refusal, not an auth one).
  const auto undo = client->Post("/api/model/undo", Bearer(kToken), "{}", "application/json");
  EXPECT_NE(undo->status, 401);
  EXPECT_NE(undo->status, 403);
  const auto scans = client->Get("/api/scans");
  ASSERT_EQ(scans->status, 200);
  EXPECT_EQ(json::parse(scans->body)["scans"][0]["pyramid"]["max_zoom"], 3);

  auto read_only = Studio(dir_->Sub("a"), false);
  auto reader = Client(*read_only);
  EXPECT_EQ(reader->Post("/api/model/undo", "{}", "application/json")->status, 401);
  const auto refused = reader->Post("/api/model/undo", Bearer(kToken), "{}", "application/json");
  EXPECT_EQ(refused->status, 403);
  EXPECT_NE(refused->body.find("read-only"), std::string::npos) << refused->body;
  EXPECT_EQ(reader->Get("/api/server")->status, 200);
  // A page of another site reaching the loopback port by DNS rebinding names another host.
  const auto rebound = reader->Get("/api/scans", {{"Host", "attacker.example"}});
  EXPECT_EQ(rebound->status, 403);
  // Writable without a token is refused at the start.
  const auto no_token = Cli({"studio", dir_->Sub("a"), "--listen", "127.0.0.1:0", "--writable"});
  EXPECT_EQ(no_token.exit_code, 1);
  EXPECT_NE(no_token.err.find("--token-file"), std::string::npos) << no_token.err;
}

TEST_F(StudioHttp, OversizedAndMalformedBodiesAreRefusedWithAMessage) {
  auto studio = Studio(CopyArchive("bodies"), true, {"--max-body", "4K"});
  auto client = Client(*studio);
  const auto big =
      client->Post("/api/model/copy", Bearer(kToken), std::string(8192, ' '), "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_NE(big->body.find("over the studio's limit of 4096 bytes"), std::string::npos)
      << big->body;
  const auto garbage =
      client->Post("/api/model/copy", Bearer(kToken), "{\"ids\": [1", "application/json");
  EXPECT_EQ(garbage->status, 400);
  EXPECT_NE(garbage->body.find("not valid JSON"), std::string::npos) << garbage->body;
  const auto wrong_type =
      client->Post("/api/model/connect", Bearer(kToken), R"({"ids": "1,2"})", "application/json");
  EXPECT_EQ(wrong_type->status, 400);
  EXPECT_NE(wrong_type->body.find("ids: not an array"), std::string::npos) << wrong_type->body;
  const auto bad_number = client->Get("/api/pick?scan=0&azimuth=east&zenith=90");
  EXPECT_EQ(bad_number->status, 400);
  EXPECT_NE(bad_number->body.find("azimuth"), std::string::npos) << bad_number->body;
  EXPECT_EQ(client->Get("/api/no-such-call")->status, 404);
  // The studio lives on.
  EXPECT_EQ(client->Get("/api/server")->status, 200);
}

TEST_F(StudioHttp, AFloodIsCutByTheCallLimit) {
  auto studio = Studio(dir_->Sub("a"), false, {"--max-calls", "2"});
  std::atomic<int> served{0}, refused{0}, other{0};
  std::vector<std::thread> flood;
  for (int i = 0; i < 24; ++i)
    flood.emplace_back([&] {
      auto client = Client(*studio);
      const auto r = client->Get("/api/image?scan=0&size=2880x1200&kind=range");
      if (r && r->status == 200)
        ++served;
      else if (r && r->status == 503 && r->body.find("--max-calls") != std::string::npos)
        ++refused;
      else
        ++other;
    });
  for (std::thread& t : flood)
    t.join();
  EXPECT_GT(served.load(), 0);
  EXPECT_GT(refused.load(), 0);
  EXPECT_EQ(other.load(), 0);
  EXPECT_EQ(Client(*studio)->Get("/api/scans")->status, 200);  // served again once it passed
}

TEST_F(StudioHttp, ImagesViewsTilesAndPicksAreWhatTheCliWritesAndPrints) {
  auto studio = Studio(dir_->Sub("a"), false);
  auto client = Client(*studio);
  for (const std::string kind : {"reflectance", "range", "normals"}) {
    const std::string png = dir_->Sub(kind + ".png");
    ASSERT_EQ(Cli({"image", dir_->Sub("a"), "--scan", "0", "--kind", kind, "-o", png}).exit_code,
              0);
    const auto image = client->Get(("/api/image?scan=0&kind=" + kind).c_str());
    ASSERT_EQ(image->status, 200) << image->body;
    EXPECT_EQ(image->get_header_value("Content-Type"), "image/png");
    EXPECT_EQ(image->body, ReadFile(png)) << kind;
  }
  // The perspective view towards the elbow, with the studio's stretch (percentiles from 256 tiles
  // spread over the scan: this scan has fewer, so it is the whole pass's too).
  ASSERT_EQ(Cli({"view", dir_->Sub("a"), "--scan", "0", "--yaw", "80", "--pitch", "5", "--fov",
                 "60", "--size", "400x300", "--stretch-tiles", "256", "-o", dir_->Sub("view.png")})
                .exit_code,
            0);
  const auto view = client->Get("/api/view?scan=0&yaw=80&pitch=5&fov=60&size=400x300");
  ASSERT_EQ(view->status, 200) << view->body;
  EXPECT_EQ(view->body, ReadFile(dir_->Sub("view.png")));
  ASSERT_EQ(Cli({"view", dir_->Sub("a"), "--scan", "0", "--yaw", "80", "--pitch", "5", "--fov",
                 "60", "--size", "400x300", "-o", dir_->Sub("exact.png")})
                .exit_code,
            0);
  EXPECT_EQ(view->body, ReadFile(dir_->Sub("exact.png")));
  // A tile of the deepest zoom is the one `asbuilt tiles --stretch-tiles 256` writes.
  ASSERT_EQ(Cli({"tiles", dir_->Sub("a"), "--scan", "0", "--stretch-tiles", "256", "-o",
                 dir_->Sub("tiles"), "-q"})
                .exit_code,
            0);
  int tiles = 0;
  for (const auto& column : std::filesystem::directory_iterator(dir_->Sub("tiles/3")))
    for (const auto& file : std::filesystem::directory_iterator(column.path())) {
      const std::string path = "/api/tiles/0/reflectance/3/" + column.path().filename().string() +
                               "/" + file.path().filename().string();
      const auto tile = client->Get(path.c_str());
      ASSERT_EQ(tile->status, 200) << path;
      EXPECT_EQ(tile->body, ReadFile(file.path().string())) << path;
      ++tiles;
    }
  EXPECT_GT(tiles, 4);
  EXPECT_EQ(client->Get("/api/tiles/0/labels/3/0/0.png")->status, 404);  // no labels layer
  // A pick at a web-map pixel on the pipe, and `asbuilt pick` in the direction it answers.
  const PixelPos on_pipe = WebPixel(110.0, 90.5);
  const auto pick = client->Get(
      ("/api/pick?scan=0&zoom=3&x=" + std::to_string(on_pipe.x) + "&y=" + std::to_string(on_pipe.y))
          .c_str());
  ASSERT_EQ(pick->status, 200) << pick->body;
  const json answer = json::parse(pick->body);
  ASSERT_FALSE(answer["range"].is_null());
  EXPECT_NEAR(answer["range"].get<double>(), 3.9 / std::sin(110 * kDegree), 0.1);
  const auto cli = Cli({"pick", dir_->Sub("a"), "--scan", "0", "--azimuth",
                        answer["azimuth"].dump(), "--zenith", answer["zenith"].dump(), "--json"});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_EQ(answer, json::parse(cli.out));
}

// The 3D view's points: QueryPointsInBox's, every step-th, inside the box asked for, relative
// to its centre; bad boxes and steps are refused naming the parameter.
TEST_F(StudioHttp, PointsAreTheBoxsEveryStepthPointRelativeToItsCentre) {
  auto studio = Studio(dir_->Sub("a"), false);
  auto client = Client(*studio);
  const json scans = json::parse(client->Get("/api/scans")->body);
  const json& scan = scans["scans"][0];
  const std::uint64_t total = scan["points"].get<std::uint64_t>();
  ASSERT_GT(total, 1000u);
  std::vector<double> b = scan["bbox_world"].get<std::vector<double>>();
  const auto box = [](const std::vector<double>& v) {
    std::string text;
    for (const double x : v)
      text += (text.empty() ? "" : ",") + std::to_string(x);
    return text;
  };
  // A box a little larger than the scan's holds all its points; step 10 keeps a tenth.
  std::vector<double> all = b;
  for (int a = 0; a < 3; ++a)
    all[a] -= 0.01, all[a + 3] += 0.01;
  struct Answer {
    std::uint32_t count = 0, truncated = 0;
    double origin[3] = {};
    std::vector<float> xyz;
  };
  const auto get = [&](const std::string& query) {
    const auto r = client->Get(("/api/points?scan=0&" + query).c_str());
    Answer a;
    EXPECT_EQ(r->status, 200) << r->body;
    if (r->status != 200 || r->body.size() < 40) return a;
    std::uint32_t head[4];
    std::memcpy(head, r->body.data(), 16);
    EXPECT_EQ(head[0], 0x54505341u);
    a.count = head[1];
    a.truncated = head[2];
    std::memcpy(a.origin, r->body.data() + 16, 24);
    EXPECT_EQ(r->body.size(), 40u + 13u * a.count);
    a.xyz.resize(3 * std::size_t{a.count});
    std::memcpy(a.xyz.data(), r->body.data() + 40, 12 * std::size_t{a.count});
    return a;
  };
  EXPECT_EQ(get("box=" + box(all) + "&limit=1000000").count, total);
  EXPECT_EQ(get("box=" + box(all) + "&step=10&limit=1000000").count, (total + 9) / 10);
  // A limit whose answer may pass --max-result (64 MiB at 13 bytes a point) is refused first.
  EXPECT_EQ(client->Get(("/api/points?scan=0&box=" + box(all) + "&limit=10000000").c_str())->status,
            413);
  const Answer limited = get("box=" + box(all) + "&limit=100");
  EXPECT_EQ(limited.count, 100u);
  EXPECT_EQ(limited.truncated, 1u);
  // The lower half in x: each point inside it, coordinates relative to its centre.
  std::vector<double> half = all;
  half[3] = (all[0] + all[3]) / 2;
  const Answer lower = get("box=" + box(half));
  EXPECT_GT(lower.count, 0u);
  EXPECT_LT(lower.count, total);
  EXPECT_NEAR(lower.origin[0], (half[0] + half[3]) / 2, 1e-9);
  for (std::uint32_t i = 0; i < lower.count; ++i)
    for (int a = 0; a < 3; ++a) {
      const double w = lower.origin[a] + lower.xyz[3 * i + static_cast<std::uint32_t>(a)];
      ASSERT_GE(w, half[static_cast<std::size_t>(a)] - 1e-4);
      ASSERT_LE(w, half[static_cast<std::size_t>(a) + 3] + 1e-4);
    }
  for (const std::string& bad :
       std::vector<std::string>{"box=1,2,3", "box=" + box(all) + "&step=0", "box=a,b,c,d,e,f"}) {
    const auto r = client->Get(("/api/points?scan=0&" + bad).c_str());
    EXPECT_EQ(r->status, 400) << bad;
    EXPECT_NE(r->body.find("parameter"), std::string::npos) << r->body;
  }
  // The model's world outlines: none on this archive, as `image --model` draws none.
  const json lines = json::parse(client->Get("/api/model/lines")->body);
  EXPECT_EQ(lines["features"], 0);
  EXPECT_TRUE(lines["polylines"].empty());
}

TEST_F(StudioHttp, FitPipeElbowCopyUndoAndExportAreWhatTheCliMakes) {
  const std::string studio_archive = CopyArchive("studio"), cli_archive = CopyArchive("cli");
  auto studio = Studio(studio_archive, true);
  auto client = Client(*studio);
  // The horizontal line left of the support, and the riser above the elbow.
  const std::string seeds[] = {SeedQuery(118, 89.3, 112, 90.7), SeedQuery(72.4, 72, 71.6, 78)};
  std::vector<std::uint64_t> pipes;
  for (int i = 0; i < 2; ++i) {
    const auto fit = client->Get(seeds[i].c_str());
    ASSERT_EQ(fit->status, 200) << fit->body;
    const json answer = json::parse(fit->body);
    EXPECT_EQ(answer["fit"]["type"], "cylinder");
    const auto& r = answer["seed_rect"];
    const std::string rect =
        r[0].dump() + "," + r[1].dump() + "," + r[2].dump() + "," + r[3].dump();
    const auto cli_fit = Cli({"fit", cli_archive, "--scan", "0", "--seed-rect", rect, "--json"});
    ASSERT_EQ(cli_fit.exit_code, 0) << cli_fit.err;
    EXPECT_EQ(answer["fit"], json::parse(cli_fit.out)) << "seed " << rect;
    const std::string surface = dir_->Sub("fit" + std::to_string(i) + ".json");
    std::ofstream(surface) << cli_fit.out;
    const auto made =
        client->Post("/api/model/from-fit", Bearer(kToken),
                     json{{"surface", answer["fit"]}, {"as", "pipe"}}.dump(), "application/json");
    ASSERT_EQ(made->status, 200) << made->body;
    const auto cli_made =
        Cli({"model", cli_archive, "from-fit", "--surface", surface, "--as", "pipe", "--json"});
    ASSERT_EQ(cli_made.exit_code, 0) << cli_made.err;
    const json features = json::parse(made->body)["features"];
    EXPECT_EQ(features, json::parse(cli_made.out)["features"]);
    ASSERT_EQ(features.size(), 1u);
    EXPECT_EQ(features[0]["type"], "pipe");
    pipes.push_back(features[0]["id"].get<std::uint64_t>());
  }
  // The elbow where the two axes meet, then a copy of it a metre up, then undo the copy.
  const auto elbow = client->Post("/api/model/connect", Bearer(kToken), json{{"ids", pipes}}.dump(),
                                  "application/json");
  ASSERT_EQ(elbow->status, 200) << elbow->body;
  const auto cli_elbow = Cli({"model", cli_archive, "connect", std::to_string(pipes[0]),
                              std::to_string(pipes[1]), "--json"});
  ASSERT_EQ(cli_elbow.exit_code, 0) << cli_elbow.err;
  EXPECT_EQ(json::parse(elbow->body)["features"], json::parse(cli_elbow.out)["features"]);
  std::uint64_t elbow_id = 0;
  const json made = json::parse(elbow->body);
  for (const json& f : made["features"])
    if (f["type"] == "elbow") elbow_id = f["id"].get<std::uint64_t>();
  ASSERT_NE(elbow_id, 0u) << elbow->body;
  const auto copy =
      client->Post("/api/model/copy", Bearer(kToken),
                   json{{"ids", {elbow_id}}, {"step", {0, 0, 1}}}.dump(), "application/json");
  ASSERT_EQ(copy->status, 200) << copy->body;
  const auto cli_copy =
      Cli({"model", cli_archive, "copy", std::to_string(elbow_id), "--step", "0,0,1", "--json"});
  ASSERT_EQ(cli_copy.exit_code, 0) << cli_copy.err;
  EXPECT_EQ(json::parse(copy->body)["features"], json::parse(cli_copy.out)["features"]);
  const auto undo = client->Post("/api/model/undo", Bearer(kToken), "{}", "application/json");
  ASSERT_EQ(undo->status, 200) << undo->body;
  ASSERT_EQ(Cli({"model", cli_archive, "undo", "-q"}).exit_code, 0);
  // The model and its STEP export: the CLI's, to the time stamp.
  const json model = json::parse(client->Get("/api/model")->body);
  const auto cli_model = Cli({"model", cli_archive, "list", "--json"});
  EXPECT_EQ(model["features"], json::parse(cli_model.out)["features"]);
  EXPECT_EQ(model["features"].size(), 3u);  // two pipes and the elbow; the copy undone
  const auto step = client->Get("/api/model/export.step");
  ASSERT_EQ(step->status, 200) << step->body;
  ASSERT_EQ(Cli({"export-model", studio_archive, "-o", dir_->Sub("cli.step"), "-q"}).exit_code, 0);
  EXPECT_EQ(WithoutTimeStamp(step->body), WithoutTimeStamp(ReadFile(dir_->Sub("cli.step"))));
  EXPECT_NE(step->body.find("elbow"), std::string::npos);
  // The outlines drawn over the image: some polylines at the pyramid's zoom.
  const json outlines = json::parse(client->Get("/api/model/outlines?scan=0")->body);
  EXPECT_EQ(outlines["zoom"], 3);
  EXPECT_GT(outlines["polylines"].size(), 3u);
}

// A flange from a fitted floor and three rim points, a prism traced on it (its near-right angles
// snapped), then move, rotate, resize and delete, and undo: each answer's features are what the
// same `asbuilt model` subcommand prints on a copy of the archive, and so is the model after.
TEST_F(StudioHttp, FlangeSteelPrismMoveRotateResizeDeleteAreWhatTheCliMakes) {
  const std::string studio_archive = CopyArchive("tools"), cli_archive = CopyArchive("tools-cli");
  auto studio = Studio(studio_archive, true);
  auto client = Client(*studio);
  const auto fit = client->Get((SeedQuery(42, 126, 48, 130) + "&type=plane").c_str());
  ASSERT_EQ(fit->status, 200) << fit->body;
  const json answer = json::parse(fit->body);
  ASSERT_EQ(answer["fit"]["type"], "plane");
  const auto& r = answer["seed_rect"];
  const std::string rect = r[0].dump() + "," + r[1].dump() + "," + r[2].dump() + "," + r[3].dump();
  const auto cli_fit =
      Cli({"fit", cli_archive, "--scan", "0", "--seed-rect", rect, "--type", "plane", "--json"});
  ASSERT_EQ(cli_fit.exit_code, 0) << cli_fit.err;
  EXPECT_EQ(answer["fit"], json::parse(cli_fit.out));
  const std::string surface = dir_->Sub("floor.json");
  std::ofstream(surface) << cli_fit.out;
  // A pick's ray meets the fitted plane where `pick --plane` says (the page's points on a plane).
  const json& n = answer["fit"]["normal"];
  const std::string plane =
      n[0].dump() + "," + n[1].dump() + "," + n[2].dump() + "," + answer["fit"]["offset"].dump();
  const auto picked =
      client->Get(("/api/pick?scan=0&azimuth=45&zenith=130&plane=" + plane).c_str());
  ASSERT_EQ(picked->status, 200) << picked->body;
  const auto cli_pick = Cli({"pick", cli_archive, "--scan", "0", "--azimuth", "45", "--zenith",
                             "130", "--plane", plane, "--json"});
  ASSERT_EQ(cli_pick.exit_code, 0) << cli_pick.err;
  EXPECT_EQ(json::parse(picked->body), json::parse(cli_pick.out));
  EXPECT_NEAR(json::parse(picked->body)["surface"]["world"][2].get<double>(), 0, 0.002);
  EXPECT_EQ(client->Get("/api/pick?scan=0&azimuth=45&zenith=130&plane=1,2")->status, 400);
  // Each edit through the studio and through the CLI: the same features.
  const auto both = [&](const std::string& route, const json& body,
                        std::vector<std::string> cli) -> json {
    const auto made = client->Post(route.c_str(), Bearer(kToken), body.dump(), "application/json");
    EXPECT_EQ(made->status, 200) << route << ": " << made->body;
    cli.insert(cli.begin(), {"model", cli_archive});
    cli.push_back("--json");
    const auto cli_made = Cli(cli);
    EXPECT_EQ(cli_made.exit_code, 0) << cli_made.err;
    if (made->status != 200 || cli_made.exit_code != 0) return json();
    const json features = json::parse(made->body)["features"];
    EXPECT_EQ(features, json::parse(cli_made.out)["features"]) << route;
    return features;
  };
  const std::vector<std::string> rim{"1.17145,1,0", "1,1.17145,0", "0.82855,1,0"};
  const json flange =
      both("/api/model/from-fit", {{"surface", answer["fit"]}, {"as", "flange"}, {"rim", rim}},
           {"from-fit", "--surface", surface, "--as", "flange", "--rim", rim[0], "--rim", rim[1],
            "--rim", rim[2]});
  ASSERT_EQ(flange.size(), 1u);
  EXPECT_EQ(flange[0]["type"], "flange");
  EXPECT_EQ(flange[0]["standard"]["size"], "NPS 8");
  // A steel member on the floor's plane from its two ends (`from-fit --as steel`).
  const std::vector<std::string> ends{"-1,2,0", "2,2.01,0"};
  const json steel = both(
      "/api/model/from-fit",
      {{"surface", answer["fit"]}, {"as", "steel"}, {"trace", ends}, {"section", "H 200x200x8x12"}},
      {"from-fit", "--surface", surface, "--as", "steel", "--trace", ends[0], "--trace", ends[1],
       "--section", "H 200x200x8x12"});
  ASSERT_EQ(steel.size(), 1u);
  EXPECT_EQ(steel[0]["type"], "steel");
  EXPECT_EQ(steel[0]["standard"]["size"], "H 200x200x8x12");
  const auto unknown = client->Post(
      "/api/model/from-fit", Bearer(kToken),
      json{{"surface", answer["fit"]}, {"as", "steel"}, {"trace", ends}, {"section", "H 1x1"}}
          .dump(),
      "application/json");
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(unknown->body.find("nearest"), std::string::npos) << unknown->body;
  const std::vector<std::string> trace{"0,0,0", "2,0.02,0", "2.01,1,0", "0,1,0"};
  const json prism =
      both("/api/model/from-fit",
           {{"surface", answer["fit"]}, {"as", "prism"}, {"trace", trace}, {"thickness", 0.2}},
           {"from-fit", "--surface", surface, "--as", "prism", "--trace", trace[0], "--trace",
            trace[1], "--trace", trace[2], "--trace", trace[3], "--thickness", "0.2"});
  ASSERT_EQ(prism.size(), 1u);
  EXPECT_EQ(prism[0]["polygon"].size(), 4u);
  const std::uint64_t f = flange[0]["id"], p = prism[0]["id"];
  const std::string fs = std::to_string(f), ps = std::to_string(p);
  EXPECT_EQ(
      both("/api/model/move", {{"ids", {p}}, {"by", {0.5, 0, 0}}}, {"move", ps, "--by", "0.5,0,0"})
          .size(),
      1u);
  EXPECT_EQ(both("/api/model/rotate",
                 {{"ids", {f}}, {"axis", {0, 0, 1}}, {"about", {1, 1, 0}}, {"deg", 30}},
                 {"rotate", fs, "--axis", "0,0,1", "--about", "1,1,0", "--deg", "30"})
                .size(),
            1u);
  const json resized =
      both("/api/model/resize", {{"ids", {f}}, {"step", 1}}, {"resize", fs, "--step", "1"});
  ASSERT_EQ(resized.size(), 1u);
  EXPECT_EQ(resized[0]["standard"]["size"], "NPS 10");
  both("/api/model/delete", {{"ids", {p}}}, {"delete", ps});
  // Bad bodies are refused naming the field; an edit the function refuses changes nothing.
  for (const json& bad : {json{{"ids", {p}}, {"by", {1, 2}}}, json{{"ids", json::array()}}})
    EXPECT_EQ(
        client->Post("/api/model/move", Bearer(kToken), bad.dump(), "application/json")->status,
        400);
  const auto no_feature = client->Post("/api/model/resize", Bearer(kToken),
                                       json{{"ids", {999}}}.dump(), "application/json");
  EXPECT_EQ(no_feature->status, 400);
  EXPECT_NE(no_feature->body.find("no feature 999"), std::string::npos) << no_feature->body;
  // Undo takes the delete back, in both.
  ASSERT_EQ(client->Post("/api/model/undo", Bearer(kToken), "{}", "application/json")->status, 200);
  ASSERT_EQ(Cli({"model", cli_archive, "undo", "-q"}).exit_code, 0);
  const json model = json::parse(client->Get("/api/model")->body);
  EXPECT_EQ(model["features"],
            json::parse(Cli({"model", cli_archive, "list", "--json"}).out)["features"]);
  EXPECT_EQ(model["features"].size(), 3u);  // the flange, the steel member and the prism
  const json history = json::parse(client->Get("/api/model/history")->body);
  EXPECT_EQ(history["versions"].size(), 7u) << history.dump();  // 7 edits, the last undone
}

// Polls GET /api/jobs/ID until the job has ended (or `until` holds of a running one).
json WaitForJob(httplib::Client& client, std::uint64_t id,
                const std::function<bool(const json&)>& until = nullptr) {
  const auto path = "/api/jobs/" + std::to_string(id);
  for (int i = 0; i < 6000; ++i) {
    const auto got = client.Get(path.c_str());
    if (!got || got->status != 200) return json{{"poll_failed", got ? got->body : "no answer"}};
    json job = json::parse(got->body);
    if (job["state"] != "running" || (until && until(job))) return job;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return json{{"poll_failed", "still running after 300 s"}};
}

// A live fit (POST /api/fit): the fit job on the seed rectangle, its region told as it grows
// (cells in blocks, and as web-map rectangles covering the seed), its result what `asbuilt fit
// --seed-rect --json` prints, and the pipe made of it the one `model from-fit` makes.
TEST_F(StudioHttp, ALiveFitTellsItsRegionAndMakesTheFeatureTheCliMakes) {
  const std::string studio_archive = CopyArchive("live"), cli_archive = CopyArchive("live-cli");
  auto studio = Studio(studio_archive, true);
  auto client = Client(*studio);
  const std::string seed = SeedQuery(118, 89.3, 112, 90.7);
  EXPECT_EQ(client->Post(seed.c_str(), "", "application/json")->status, 401);
  const auto started = client->Post(seed.c_str(), Bearer(kToken), "", "application/json");
  ASSERT_EQ(started->status, 202) << started->body;
  const json job = json::parse(started->body);
  EXPECT_EQ(job["job"], "fit");
  const json ended = WaitForJob(*client, job["id"]);
  ASSERT_EQ(ended["state"], "done") << ended.dump();
  const auto& r = job["seed_rect"];
  const std::string rect = r[0].dump() + "," + r[1].dump() + "," + r[2].dump() + "," + r[3].dump();
  const auto cli_fit = Cli({"fit", cli_archive, "--scan", "0", "--seed-rect", rect, "--json"});
  ASSERT_EQ(cli_fit.exit_code, 0) << cli_fit.err;
  EXPECT_EQ(ended["result"], json::parse(cli_fit.out));
  // The region told last is the fitted one; its rectangles cover the seed's middle.
  const json& region = ended["partial"]["region"];
  EXPECT_EQ(region["final"], true);
  EXPECT_EQ(region["points"], ended["result"]["vertices"]);
  EXPECT_EQ(region["type"], "cylinder");
  ASSERT_EQ(ended["pixels"]["zoom"], 3);
  const PixelPos middle = WebPixel(115, 90);
  std::size_t covering = 0;
  for (const json& q : ended["pixels"]["rects"]) {
    EXPECT_LT(q[0].get<double>(), q[2].get<double>());
    EXPECT_LE(q[1].get<double>(), q[3].get<double>());
    covering += q[0] <= middle.x && middle.x <= q[2] && q[1] <= middle.y && middle.y <= q[3];
  }
  EXPECT_GE(covering, 1u) << ended["pixels"].dump();
  // The pipe of the live fit is the CLI's.
  const std::string surface = dir_->Sub("live-fit.json");
  std::ofstream(surface) << cli_fit.out;
  const auto made =
      client->Post("/api/model/from-fit", Bearer(kToken),
                   json{{"surface", ended["result"]}, {"as", "pipe"}}.dump(), "application/json");
  ASSERT_EQ(made->status, 200) << made->body;
  const auto cli_made =
      Cli({"model", cli_archive, "from-fit", "--surface", surface, "--as", "pipe", "--json"});
  ASSERT_EQ(cli_made.exit_code, 0) << cli_made.err;
  EXPECT_EQ(json::parse(made->body)["features"], json::parse(cli_made.out)["features"]);
  // Bad seeds are the GET's errors.
  EXPECT_EQ(
      client->Post("/api/fit?scan=0&zoom=3&x0=1", Bearer(kToken), "", "application/json")->status,
      400);
}

// Long jobs started by a POST: detect's primitives and the labels it writes, model auto's
// features and smoothing's layer are what `asbuilt detect|model auto|smooth` make on a copy of the
// archive; a smoothing cancelled while it runs stops (what it committed kept) and resumes when
// started again; bad names, bad parameters, a second writer and a read-only studio are refused.
TEST_F(StudioHttp, LongJobsAreTheCliJobsWithProgressAndCancel) {
  const std::string studio_archive = CopyArchive("jobs"), cli_archive = CopyArchive("jobs-cli");
  auto studio = Studio(studio_archive, true);
  auto client = Client(*studio);
  const auto start = [&](const json& body) {
    return client->Post("/api/jobs", Bearer(kToken), body.dump(), "application/json");
  };
  const json listed = json::parse(client->Get("/api/jobs")->body);
  std::set<std::string> names;
  for (const json& a : listed["available"])
    names.insert(a["name"].get<std::string>());
  for (const char* name : {"detect", "model_auto", "smooth"})
    EXPECT_TRUE(names.count(name)) << name;
  EXPECT_EQ(start({{"job", "no-such-job"}})->status, 404);
  const auto bad = start({{"job", "detect"}, {"parameters", {{"angle", 0}}}});
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("parameter angle"), std::string::npos) << bad->body;
  // Smoothing: progress while it runs, then cancelled.
  const json smooth{{"job", "smooth"}, {"parameters", {{"iterations", 3}}}};
  const auto started = start(smooth);
  ASSERT_EQ(started->status, 202) << started->body;
  const std::uint64_t first = json::parse(started->body)["id"];
  const auto second_writer = start({{"job", "detect"}});
  EXPECT_EQ(second_writer->status, 409) << second_writer->body;
  const json running = WaitForJob(*client, first, [](const json& j) {
    return j["progress"].is_object() && j["progress"]["done"].get<std::uint64_t>() > 0;
  });
  ASSERT_EQ(running["state"], "running") << running.dump();
  EXPECT_GT(running["progress"]["fraction"].get<double>(), 0.0);
  EXPECT_LT(running["progress"]["fraction"].get<double>(), 1.0);
  const auto cancel = client->Post(("/api/jobs/" + std::to_string(first) + "/cancel").c_str(),
                                   Bearer(kToken), "{}", "application/json");
  ASSERT_EQ(cancel->status, 200) << cancel->body;
  const json cancelled = WaitForJob(*client, first);
  EXPECT_EQ(cancelled["state"], "cancelled") << cancelled.dump();
  // Started again, it resumes; its layer is the CLI's.
  const auto again = start(smooth);
  ASSERT_EQ(again->status, 202) << again->body;
  const json resumed = WaitForJob(*client, json::parse(again->body)["id"]);
  ASSERT_EQ(resumed["state"], "done") << resumed.dump();
  EXPECT_GT(resumed["result"]["scans"][0]["tiles_done_before"].get<std::uint64_t>(), 0u);
  ASSERT_EQ(Cli({"smooth", cli_archive, "--iterations", "3", "-q"}).exit_code, 0);
  for (const std::string& archive : {studio_archive, cli_archive})
    ASSERT_EQ(Cli({"export-points", archive, "--scan", "0", "--layer", "smoothed", "-o",
                   archive + ".ply", "-q"})
                  .exit_code,
              0);
  EXPECT_EQ(ReadFile(studio_archive + ".ply"), ReadFile(cli_archive + ".ply"));
  // Detection, then automatic modelling.
  const auto detect = start({{"job", "detect"}});
  ASSERT_EQ(detect->status, 202) << detect->body;
  json detected = WaitForJob(*client, json::parse(detect->body)["id"]);
  ASSERT_EQ(detected["state"], "done") << detected.dump();
  ASSERT_EQ(Cli({"detect", cli_archive, "-o", dir_->Sub("detect.json"), "-q"}).exit_code, 0);
  json cli_detected = json::parse(ReadFile(dir_->Sub("detect.json")));
  for (json* j : {&detected["result"], &cli_detected})
    for (auto& scan : (*j)["scans"])
      scan.erase("seconds");
  EXPECT_EQ(detected["result"], cli_detected);
  const auto modelled = start({{"job", "model_auto"}});
  ASSERT_EQ(modelled->status, 202) << modelled->body;
  const json made = WaitForJob(*client, json::parse(modelled->body)["id"]);
  ASSERT_EQ(made["state"], "done") << made.dump();
  ASSERT_EQ(Cli({"model", cli_archive, "auto", "-q"}).exit_code, 0);
  EXPECT_EQ(json::parse(client->Get("/api/model")->body)["features"],
            json::parse(Cli({"model", cli_archive, "list", "--json"}).out)["features"]);
  EXPECT_GT(made["result"]["counts"]["pipes"].get<int>(), 0) << made.dump();
  // A job that writes drops the tiles cached: a normals tile after `normals` of another window
  // is the new layer's (what a studio started afresh answers), not the one answered before.
  const PixelPos on_pipe = WebPixel(110, 90.3);
  const std::string tile = "/api/tiles/0/normals/3/" +
                           std::to_string(static_cast<int>(on_pipe.x) / 256) + "/" +
                           std::to_string(static_cast<int>(on_pipe.y) / 256) + ".png";
  const auto tile_before = client->Get(tile.c_str());
  ASSERT_EQ(tile_before->status, 200) << tile_before->body;
  const auto normals = start({{"job", "normals"}, {"parameters", {{"window", 15}}}});
  ASSERT_EQ(normals->status, 202) << normals->body;
  ASSERT_EQ(WaitForJob(*client, json::parse(normals->body)["id"])["state"], "done");
  const auto tile_after = client->Get(tile.c_str());
  ASSERT_EQ(tile_after->status, 200);
  EXPECT_TRUE(tile_after->body != tile_before->body) << "the tile cached before the job";
  // A read-only studio starts no job; its tile is the writable one's after the job.
  auto read_only = Studio(studio_archive, false);
  EXPECT_EQ(Client(*read_only)
                ->Post("/api/jobs", Bearer(kToken), smooth.dump(), "application/json")
                ->status,
            403);
  EXPECT_TRUE(Client(*read_only)->Get(tile.c_str())->body == tile_after->body);
}

}  // namespace
}  // namespace asbuilt
