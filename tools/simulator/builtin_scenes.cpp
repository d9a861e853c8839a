#include "tools/simulator/builtin_scenes.hpp"

#include <cmath>

#include "tools/simulator/csg.hpp"

namespace asbuilt::sim {
namespace {

constexpr double kDegree = kPi / 180.0;
constexpr double kMm = 0.001;

// Collects objects; Finish() prepares them (a failure there is a bug in this file).
class SceneBuilder {
 public:
  explicit SceneBuilder(std::string name) { scene_.name = std::move(name); }

  SceneObject& Add(Shape shape, std::string name, std::string role, double albedo,
                   std::string group = "") {
    SceneObject object;
    object.shape = std::move(shape);
    object.name = std::move(name);
    object.role = std::move(role);
    object.group = std::move(group);
    object.albedo = albedo;
    scene_.objects.push_back(std::move(object));
    return scene_.objects.back();
  }

  void Rectangle(const Vec3& corner, const Vec3& u, const Vec3& v, std::string name,
                 std::string role, double albedo) {
    RectangleShape s;
    s.corner = corner;
    s.u = u;
    s.v = v;
    Add(s, std::move(name), std::move(role), albedo);
  }

  void Box(const Vec3& center, const Vec3& size, const Mat3& rotation, std::string name,
           std::string role, double albedo, std::string group = "") {
    BoxShape s;
    s.center = center;
    s.size = size;
    s.rotation = rotation;
    Add(s, std::move(name), std::move(role), albedo, std::move(group));
  }

  void Cylinder(const Vec3& start, const Vec3& end, double radius, bool caps, std::string name,
                std::string role, double albedo, std::string group = "") {
    CylinderShape s;
    s.start = start;
    s.end = end;
    s.radius = radius;
    s.caps = caps;
    Add(s, std::move(name), std::move(role), albedo, std::move(group));
  }

  void Cone(const Vec3& start, const Vec3& end, double r0, double r1, std::string name,
            std::string role, double albedo, std::string group = "") {
    ConeShape s;
    s.start = start;
    s.end = end;
    s.start_radius = r0;
    s.end_radius = r1;
    Add(s, std::move(name), std::move(role), albedo, std::move(group));
  }

  void Torus(const Vec3& center, const Vec3& axis, const Vec3& start_direction, double major,
             double minor, double sweep_deg, std::string name, std::string role, double albedo,
             std::string group = "") {
    TorusShape s;
    s.center = center;
    s.axis = axis;
    s.start_direction = start_direction;
    s.major_radius = major;
    s.minor_radius = minor;
    s.sweep = sweep_deg * kDegree;
    Add(s, std::move(name), std::move(role), albedo, std::move(group));
  }

  void Sphere(const Vec3& center, double radius, std::string name, std::string role,
              double albedo) {
    SphereShape s;
    s.center = center;
    s.radius = radius;
    Add(s, std::move(name), std::move(role), albedo);
  }

  // An H/I-beam from start to end: two flange plates and a web, `up` along the section height.
  void IBeam(const Vec3& start, const Vec3& end, const Vec3& up, double height, double width,
             double web, double flange, const std::string& name, double albedo) {
    const Vec3 axis = (end - start).normalized();
    const Vec3 u = (up - up.dot(axis) * axis).normalized();
    Mat3 rotation;
    rotation.col(0) = axis;
    rotation.col(1) = u.cross(axis);
    rotation.col(2) = u;
    const Vec3 mid = 0.5 * (start + end);
    const double length = (end - start).norm();
    const double offset = 0.5 * (height - flange);
    Box(mid + offset * u, {length, width, flange}, rotation, name + " top flange", "beam", albedo,
        name);
    Box(mid - offset * u, {length, width, flange}, rotation, name + " bottom flange", "beam",
        albedo, name);
    Box(mid, {length, web, height - 2 * flange}, rotation, name + " web", "beam", albedo, name);
  }

  Scene& scene() { return scene_; }

  Result<Scene> Finish() {
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      if (Status status = PrepareShape(scene_.objects[i].shape); !status.ok())
        return Status::Internal("built-in scene " + scene_.name + ": object " + std::to_string(i) +
                                " (" + scene_.objects[i].name + "): " + status.message());
    }
    if (Status status = ValidateSubtractions(scene_.objects); !status.ok())
      return Status::Internal("built-in scene " + scene_.name + ": " + status.message());
    if (scene_.model) {
      if (Status status = ValidateSlabModel(*scene_.model); !status.ok())
        return Status::Internal("built-in scene " + scene_.name + ": " + status.message());
    }
    return std::move(scene_);
  }

 private:
  Scene scene_;
};

Mat3 RotZ(double deg) {
  return AxisAngleRotation(Vec3::UnitZ(), deg * kDegree);
}

// ---- pipe-rack ------------------------------------------------------------------------------

struct PipeSize {
  const char* label;      // e.g. "NPS 8" or "200A"
  double od;              // pipe outer diameter, m (ASME B36.10M / JIS G 3452, G 3454)
  double flange_od;       // m (ASME B16.5 class 150 / JIS B 2220 10K)
  double flange_t;        // flange thickness, m
  double bend_radius;     // long-radius elbow centre-to-end, m (ASME B16.9 / JIS B 2312)
  double reducer_length;  // concentric reducer end-to-end from this size, m (ASME B16.9)
};

constexpr PipeSize kNps3{"NPS 3", 88.9 * kMm, 190.5 * kMm, 24 * kMm, 114.3 * kMm, 89 * kMm};
constexpr PipeSize kNps4{"NPS 4", 114.3 * kMm, 228.6 * kMm, 24 * kMm, 152.4 * kMm, 102 * kMm};
constexpr PipeSize kNps6{"NPS 6", 168.3 * kMm, 279.4 * kMm, 25 * kMm, 228.6 * kMm, 140 * kMm};
constexpr PipeSize kNps8{"NPS 8", 219.1 * kMm, 342.9 * kMm, 29 * kMm, 304.8 * kMm, 152 * kMm};
constexpr PipeSize kNps10{"NPS 10", 273.1 * kMm, 406.4 * kMm, 30 * kMm, 381.0 * kMm, 178 * kMm};
constexpr PipeSize kNps12{"NPS 12", 323.8 * kMm, 482.6 * kMm, 32 * kMm, 457.2 * kMm, 203 * kMm};
constexpr PipeSize kJis80{"80A", 89.1 * kMm, 185 * kMm, 18 * kMm, 114.3 * kMm, 89 * kMm};
constexpr PipeSize kJis100{"100A", 114.3 * kMm, 210 * kMm, 18 * kMm, 152.4 * kMm, 102 * kMm};
constexpr PipeSize kJis150{"150A", 165.2 * kMm, 280 * kMm, 22 * kMm, 228.6 * kMm, 140 * kMm};
constexpr PipeSize kJis200{"200A", 216.3 * kMm, 330 * kMm, 22 * kMm, 304.8 * kMm, 152 * kMm};

// A flange pair (two flanges back to back) at x on a run along x.
void FlangePair(SceneBuilder& b, const PipeSize& size, double x, double y, double z,
                const std::string& group, double albedo) {
  const double r = 0.5 * size.flange_od, t = size.flange_t;
  b.Cylinder({x - t, y, z}, {x, y, z}, r, true, group + " flange", "flange", albedo, group);
  b.Cylinder({x, y, z}, {x + t, y, z}, r, true, group + " flange", "flange", albedo, group);
}

// A run along +x from x0 to x_turn at height z, in segments joined by flange pairs at `joints`,
// an optional reducer to `reduced` after the joint at `reduce_at`, then a long-radius elbow down
// and a vertical leg ending in a flange above the floor.
void PipeRun(SceneBuilder& b, const std::string& group, const PipeSize& first,
             const PipeSize* reduced, double reduce_at, double y, double z_axis_of_first, double x0,
             double x_turn, const std::vector<double>& joints, double albedo) {
  const PipeSize* size = &first;
  double x = x0;
  const double z = z_axis_of_first;
  for (std::size_t k = 0; k <= joints.size(); ++k) {
    const double x_end = k < joints.size() ? joints[k] : x_turn;
    b.Cylinder({x, y, z}, {x_end, y, z}, 0.5 * size->od, false, group + " " + size->label + " pipe",
               "pipe", albedo, group);
    if (k == joints.size()) break;
    FlangePair(b, *size, x_end, y, z, group, albedo);
    x = x_end + size->flange_t;
    if (reduced != nullptr && x_end == reduce_at) {
      // Concentric reducer, straight cone over the fitting's end-to-end length.
      const double length = size->reducer_length;
      b.Cone({x, y, z}, {x + length, y, z}, 0.5 * size->od, 0.5 * reduced->od,
             group + " reducer " + size->label + " x " + reduced->label, "reducer", albedo, group);
      x += length;
      size = reduced;
    }
  }
  // Elbow from +x to -z: centre below the run's end, starting at +z from the centre.
  const double bend = size->bend_radius;
  b.Torus({x_turn, y, z - bend}, Vec3::UnitY(), Vec3::UnitZ(), bend, 0.5 * size->od, 90,
          group + " " + size->label + " elbow 90 LR", "elbow", albedo, group);
  const Vec3 leg_top(x_turn + bend, y, z - bend);
  const Vec3 leg_bottom(x_turn + bend, y, 0.6);
  b.Cylinder(leg_top, leg_bottom, 0.5 * size->od, false, group + " " + size->label + " riser",
             "pipe", albedo, group);
  b.Cylinder(leg_bottom - Vec3(0, 0, size->flange_t), leg_bottom, 0.5 * size->flange_od, true,
             group + " flange", "flange", albedo, group);
}

// A branch going up from a run at (x, y, z): the tee's branch, an elbow to +x, a stub and a
// blind flange.
void Tee(SceneBuilder& b, const std::string& group, const PipeSize& size, double x, double y,
         double z, double top, double albedo) {
  const double r = 0.5 * size.od, bend = size.bend_radius;
  b.Cylinder({x, y, z}, {x, y, top}, r, false, group + " tee branch", "tee", albedo, group);
  b.Torus({x + bend, y, top}, Vec3::UnitY(), -Vec3::UnitX(), bend, r, 90, group + " branch elbow",
          "elbow", albedo, group);
  const Vec3 stub_start(x + bend, y, top + bend), stub_end(x + bend + 1.5, y, top + bend);
  b.Cylinder(stub_start, stub_end, r, false, group + " branch pipe", "pipe", albedo, group);
  b.Cylinder(stub_end, stub_end + Vec3(size.flange_t, 0, 0), 0.5 * size.flange_od, true,
             group + " blind flange", "flange", albedo, group);
}

Result<Scene> PipeRack() {
  SceneBuilder b("pipe-rack");
  // Hall: floor, walls, roof.
  b.Rectangle({-10, -15, 0}, {68, 0, 0}, {0, 30, 0}, "floor", "floor", 0.3);
  b.Box({24, -15.15, 6}, {68.6, 0.3, 12}, Mat3::Identity(), "south wall", "wall", 0.6);
  b.Box({24, 15.15, 6}, {68.6, 0.3, 12}, Mat3::Identity(), "north wall", "wall", 0.6);
  b.Box({-10.15, 0, 6}, {0.3, 30, 12}, Mat3::Identity(), "west wall", "wall", 0.6);
  b.Box({58.15, 0, 6}, {0.3, 30, 12}, Mat3::Identity(), "east wall", "wall", 0.6);
  b.Rectangle({-10.3, -15.3, 12}, {68.6, 0, 0}, {0, 30.6, 0}, "roof", "ceiling", 0.5);

  // Steel: 9 bents of two HW 300×300 columns and two H 250×250 cross beams; H 200×200
  // longitudinal beams between bents at both levels; X-bracing in three bays.
  const double steel = 0.45;
  const double levels[2] = {4.0, 7.0};  // top of steel
  for (int k = 0; k <= 8; ++k) {
    const double x = 6.0 * k;
    for (double y : {-3.0, 3.0})
      b.IBeam({x, y, 0}, {x, y, 8}, Vec3::UnitX(), 0.3, 0.3, 0.010, 0.015,
              "bent " + std::to_string(k) + " column y" + (y < 0 ? "-" : "+"), steel);
    for (double level : levels)
      b.IBeam({x, -2.85, level - 0.125}, {x, 2.85, level - 0.125}, Vec3::UnitZ(), 0.25, 0.25, 0.009,
              0.014,
              "bent " + std::to_string(k) + " beam z" + std::to_string(static_cast<int>(level)),
              steel);
  }
  for (int k = 0; k < 8; ++k) {
    const double x0 = 6.0 * k + 0.15, x1 = 6.0 * (k + 1) - 0.15;
    for (double y : {-3.0, 3.0})
      for (double level : levels)
        b.IBeam({x0, y, level - 0.1}, {x1, y, level - 0.1}, Vec3::UnitZ(), 0.2, 0.2, 0.008, 0.012,
                "bay " + std::to_string(k) + " beam y" + (y < 0 ? "-" : "+") + " z" +
                    std::to_string(static_cast<int>(level)),
                steel);
  }
  for (int bay : {0, 4, 7}) {
    const double x0 = 6.0 * bay + 0.2, x1 = 6.0 * (bay + 1) - 0.2;
    for (double y : {-3.3, 3.3}) {
      for (int diagonal = 0; diagonal < 2; ++diagonal) {
        const Vec3 a(x0, y, diagonal ? 3.7 : 0.2), c(x1, y, diagonal ? 0.2 : 3.7);
        const Vec3 axis = (c - a).normalized();
        Mat3 rotation;
        rotation.col(0) = axis;
        rotation.col(1) = Vec3::UnitY();
        rotation.col(2) = axis.cross(Vec3::UnitY());
        b.Box(0.5 * (a + c), {(c - a).norm(), 0.08, 0.08}, rotation,
              "bay " + std::to_string(bay) + " brace", "brace", steel);
      }
    }
  }

  // Pipes. Level 1: six runs to x = 50; level 2: five runs to x = 52 (so their risers clear
  // level 1's).
  struct RunSpec {
    const PipeSize* size;
    const PipeSize* reduced;
    double y;
    double albedo;
  };
  const RunSpec level1[] = {{&kNps8, &kNps6, -2.4, 0.55},  {&kNps6, nullptr, -1.5, 0.35},
                            {&kNps4, nullptr, -0.6, 0.7},  {&kJis150, nullptr, 0.3, 0.4},
                            {&kJis100, nullptr, 1.2, 0.6}, {&kNps10, nullptr, 2.2, 0.3}};
  const RunSpec level2[] = {{&kNps12, &kNps10, -2.2, 0.5},
                            {&kJis200, nullptr, -1.0, 0.65},
                            {&kNps3, nullptr, 0.2, 0.45},
                            {&kJis80, nullptr, 1.3, 0.35},
                            {&kNps6, nullptr, 2.3, 0.6}};
  const std::vector<double> joints = {11, 24, 37};
  const double shoe_height = 0.1;
  auto shoes = [&](const std::string& group, const RunSpec& run, double level, double x_end) {
    for (int k = 0; k <= 8; ++k) {
      const double x = 6.0 * k;
      if (x > x_end) break;
      b.Box({x, run.y, level + 0.5 * shoe_height}, {0.2, 0.15, shoe_height}, Mat3::Identity(),
            group + " shoe", "pipe shoe", 0.4, group);
    }
  };
  int line = 0;
  for (const RunSpec& run : level1) {
    const std::string group = "line " + std::to_string(++line);
    const double z = levels[0] + shoe_height + 0.5 * run.size->od;
    shoes(group, run, levels[0], 50);
    PipeRun(b, group, *run.size, run.reduced, 24, run.y, z, -2, 50, joints, run.albedo);
  }
  for (const RunSpec& run : level2) {
    const std::string group = "line " + std::to_string(++line);
    const double z = levels[1] + shoe_height + 0.5 * run.size->od;
    shoes(group, run, levels[1], 52);
    PipeRun(b, group, *run.size, run.reduced, 24, run.y, z, -2, 52, joints, run.albedo);
  }
  // Tees on two level-1 lines, between bents.
  for (int index : {1, 3}) {
    const RunSpec& run = level1[index];
    const double z = levels[0] + shoe_height + 0.5 * run.size->od;
    for (double x : {15.0, 27.0})
      Tee(b,
          "line " + std::to_string(index + 1) + " branch at x" +
              std::to_string(static_cast<int>(x)),
          *run.size, x, run.y, z, 5.5, run.albedo);
  }

  // Equipment: vertical tanks with domed heads, pumps, a horizontal vessel on saddles.
  for (int k = 0; k < 4; ++k) {
    const double x = 5.0 + 10.0 * k;
    const std::string group = "tank " + std::to_string(k + 1);
    b.Cylinder({x, -9, 0}, {x, -9, 3}, 1.0, true, group + " shell", "tank", 0.7, group);
    b.Sphere({x, -9, 3}, 1.0, group + " head", "tank head", 0.7);
  }
  for (int k = 0; k < 4; ++k) {
    const double x = 5.0 + 10.0 * k;
    const std::string group = "pump " + std::to_string(k + 1);
    b.Box({x, 8, 0.15}, {1.2, 0.6, 0.3}, Mat3::Identity(), group + " base", "pump base", 0.3,
          group);
    b.Cylinder({x - 0.5, 8, 0.55}, {x + 0.1, 8, 0.55}, 0.2, true, group + " motor", "motor", 0.5,
               group);
    b.Sphere({x + 0.35, 8, 0.55}, 0.25, group + " casing", "pump casing", 0.4);
  }
  b.Cylinder({20, 9, 1.6}, {26, 9, 1.6}, 1.2, false, "vessel shell", "vessel", 0.65, "vessel");
  b.Sphere({20, 9, 1.6}, 1.2, "vessel head west", "vessel head", 0.65);
  b.Sphere({26, 9, 1.6}, 1.2, "vessel head east", "vessel head", 0.65);
  b.Box({21, 9, 0.25}, {0.3, 1.6, 0.5}, Mat3::Identity(), "vessel saddle", "saddle", 0.4, "vessel");
  b.Box({25, 9, 0.25}, {0.3, 1.6, 0.5}, Mat3::Identity(), "vessel saddle", "saddle", 0.4, "vessel");

  b.scene().station_area = StationArea{{2, -1}, {46, 1}, 1.6};
  return b.Finish();
}

// ---- hall -----------------------------------------------------------------------------------

Result<Scene> Hall() {
  SceneBuilder b("hall");
  const double stone = 0.55;
  b.Rectangle({0, -8, 0}, {40, 0, 0}, {0, 16, 0}, "floor", "floor", 0.35);
  b.Box({20, -8.4, 6}, {41.6, 0.8, 12}, Mat3::Identity(), "south wall", "wall", stone);
  b.Box({20, 8.4, 6}, {41.6, 0.8, 12}, Mat3::Identity(), "north wall", "wall", stone);
  b.Box({-0.4, 0, 6}, {0.8, 16, 12}, Mat3::Identity(), "west wall", "wall", stone);
  b.Box({40.4, 0, 6}, {0.8, 16, 12}, Mat3::Identity(), "east wall", "wall", stone);
  b.Rectangle({-0.8, -8.8, 12}, {41.6, 0, 0}, {0, 17.6, 0}, "ceiling", "ceiling", 0.6);

  const double abacus_top = 6.15;
  for (int row = 0; row < 2; ++row) {
    const double y = row == 0 ? -4.0 : 4.0;
    for (int k = 0; k < 8; ++k) {
      const double x = 2.5 + 5.0 * k;
      const std::string group =
          std::string("column ") + (row == 0 ? "S" : "N") + std::to_string(k + 1);
      b.Box({x, y, 0.2}, {0.9, 0.9, 0.4}, Mat3::Identity(), group + " plinth", "plinth", 0.5,
            group);
      b.Torus({x, y, 0.46}, Vec3::UnitZ(), Vec3::UnitX(), 0.38, 0.06, 360, group + " base torus",
              "moulding", 0.5, group);
      b.Cylinder({x, y, 0.4}, {x, y, 5.4}, 0.35, false, group + " shaft", "column", 0.6, group);
      b.Cone({x, y, 5.4}, {x, y, 5.9}, 0.35, 0.55, group + " capital", "capital", 0.55, group);
      b.Box({x, y, 6.025}, {1.2, 1.2, 0.25}, Mat3::Identity(), group + " abacus", "abacus", 0.5,
            group);
    }
    // Arcade arches between neighbouring columns, springing from the abaci.
    for (int k = 0; k < 7; ++k) {
      const double x = 5.0 + 5.0 * k;
      b.Torus({x, y, abacus_top}, Vec3::UnitY(), -Vec3::UnitX(), 2.05, 0.3, 180,
              std::string("arcade arch ") + (row == 0 ? "S" : "N") + std::to_string(k + 1), "arch",
              0.5);
    }
  }
  for (int k = 0; k < 8; ++k) {
    const double x = 2.5 + 5.0 * k;
    // Transverse arch over the nave, from the south column to the north one.
    b.Torus({x, 0, abacus_top}, -Vec3::UnitX(), -Vec3::UnitY(), 3.55, 0.35, 180,
            "nave arch " + std::to_string(k + 1), "arch", 0.5);
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? -1.0 : 1.0;
      const std::string tag = std::string(side == 0 ? "S" : "N") + std::to_string(k + 1);
      // Pilaster on the wall opposite each column, and the aisle arch between them.
      b.Box({x, sign * 7.8, 0.5 * abacus_top - 0.1}, {0.6, 0.4, abacus_top - 0.2}, Mat3::Identity(),
            "pilaster " + tag, "pilaster", stone);
      b.Box({x, sign * 7.75, abacus_top - 0.1}, {0.8, 0.5, 0.2}, Mat3::Identity(),
            "pilaster capital " + tag, "capital", 0.5);
      b.Torus({x, sign * 6.025, abacus_top}, -Vec3::UnitX(), -Vec3::UnitY(), 1.575, 0.25, 180,
              "aisle arch " + tag, "arch", 0.5);
      // A dark window pane set a millimetre in front of the wall, between pilasters.
      if (k < 7) {
        const double wall = sign * (8.0 - 0.001);
        b.Rectangle({x + 1.5, wall, 7.5}, {2.0, 0, 0}, {0, 0, 3.0}, "window " + tag, "window",
                    0.05);
      }
    }
  }
  // A stepped dais with an altar block at the east end.
  for (int step = 0; step < 3; ++step) {
    const double depth = 6.0 - 1.0 * step;
    b.Box({40.0 - 0.5 * depth, 0, 0.1 + 0.2 * step}, {depth, 8.0 - step, 0.2}, Mat3::Identity(),
          "dais step " + std::to_string(step + 1), "step", 0.45);
  }
  b.Box({37.5, 0, 1.1}, {1.2, 2.5, 1.0}, Mat3::Identity(), "altar", "altar", 0.7);
  b.scene().station_area = StationArea{{4, -1.5}, {36, 1.5}, 1.6};
  return b.Finish();
}

// ---- monument -------------------------------------------------------------------------------

Result<Scene> Monument() {
  SceneBuilder b("monument");
  PlaneShape ground;
  ground.point = Vec3::Zero();
  ground.normal = Vec3::UnitZ();
  b.Add(ground, "ground", "ground", 0.3);
  const double earth = 0.4;
  // Four terraces, 2 m each, stacked; every block reaches down to the ground. Terrace 0 stops
  // 2 m short of the front: the façade block fills that slab.
  for (int k = 0; k < 4; ++k) {
    const double side = 30.0 - 6.0 * k, top = 2.0 * (k + 1);
    HeightFieldShape s;
    const double front = k == 0 ? -13.0 : -0.5 * side;
    s.origin = Vec3(-0.5 * side, front, top);
    s.size = Vec2(side, 0.5 * side - front);
    s.base = top;
    s.cell = 0.1;
    s.noise = HeightFieldNoise{0.04, 2.0, 4, 101u + static_cast<unsigned>(k)};
    if (k > 0) s.erosion = HeightFieldErosion{0.8, 0.3};
    b.Add(std::move(s), "terrace " + std::to_string(k + 1), "terrace", earth);
  }
  {
    // The façade: local u = +x, v = +z, w = -y (out of the façade, towards the visitor).
    HeightFieldShape s;
    s.origin = Vec3(-15, -15, 0);
    s.rotation.col(0) = Vec3::UnitX();
    s.rotation.col(1) = Vec3::UnitZ();
    s.rotation.col(2) = -Vec3::UnitY();
    s.size = Vec2(30, 2);
    s.base = 2.0;
    s.cell = 0.04;
    s.noise = HeightFieldNoise{0.015, 0.6, 3, 7};
    s.dents.push_back(HeightFieldDent{Vec2(21, 0.9), Vec2(1.8, 0.85), 1.6});  // the breach
    s.dents.push_back(HeightFieldDent{Vec2(8, 1.5), Vec2(0.6, 0.4), 0.25});   // spalling
    b.Add(std::move(s), "facade", "facade", 0.45);
  }
  for (int k = 0; k < 8; ++k) {
    HeightFieldShape s;
    const double top = 0.25 * (k + 1);
    s.origin = Vec3(-2, -18.2 + 0.4 * k, top);
    s.size = Vec2(4, 0.4);
    s.base = top;
    s.cell = 0.04;
    s.noise = HeightFieldNoise{0.01, 0.3, 2, 200u + static_cast<unsigned>(k)};
    s.erosion = HeightFieldErosion{0.1, 0.05};
    b.Add(std::move(s), "step " + std::to_string(k + 1), "step", 0.5);
  }
  // Rubble at the foot of the breach.
  b.Sphere({5.2, -15.8, 0.25}, 0.3, "boulder", "rubble", 0.35);
  b.Sphere({6.8, -16.3, 0.18}, 0.22, "boulder", "rubble", 0.35);
  b.Sphere({7.5, -15.6, 0.3}, 0.38, "boulder", "rubble", 0.35);
  b.Box({4.6, -16.6, 0.15}, {0.5, 0.3, 0.3}, RotZ(25), "fallen block", "rubble", 0.45);
  b.Box({6.0, -17.0, 0.1}, {0.4, 0.4, 0.24}, AxisAngleRotation(Vec3(1, 1, 0), 20 * kDegree),
        "fallen block", "rubble", 0.45);
  b.Box({8.3, -16.1, 0.12}, {0.6, 0.35, 0.25}, RotZ(-40), "fallen block", "rubble", 0.45);
  b.scene().station_area = StationArea{{-12, -25}, {12, -20}, 1.6};
  return b.Finish();
}

// ---- monument-damaged ----------------------------------------------------------------------

// The monument's four terraces with plane faces (the undamaged model M^S is then exact), and three
// known damages with analytic volumes: a V-shaped breach cut through the front of the lowest
// terrace, a hemispherical cavity in the same façade and a ramp of earth added in front of it.
Result<Scene> MonumentDamaged() {
  SceneBuilder b("monument-damaged");
  PlaneShape ground;
  b.Add(ground, "ground", "ground", 0.3);
  SlabModel model;
  for (int k = 0; k < 4; ++k) {
    // Terrace k: a 30 − 6k m square, 2 m high, standing on the one below. The scene's box reaches
    // down to the ground (no coincident faces between boxes); the model stacks slabs.
    const double side = 30.0 - 6.0 * k, top = 2.0 * (k + 1);
    b.Box({0, 0, 0.5 * top}, {side, side, top}, Mat3::Identity(),
          "terrace " + std::to_string(k + 1), "terrace", 0.4);
    model.slabs.push_back(Slab{Vec2::Zero(), Vec2(side, side), top - 2.0, top});
  }
  model.layer_ends = {1, 2, 4};  // three layers: terrace 1, terrace 2, terraces 3 and 4
  b.scene().model = model;
  const std::uint32_t terrace1 = 1;
  const double front = -15.0;  // the façade plane y = −15 of terrace 1 (top at z = 2)
  {
    // Breach: a V notch, apex at z = 0.6, 3 m wide at the terrace top, 1.6 m deep into the façade.
    // The cutter reaches 0.5 m beyond the façade and above the top so that no face of it is
    // coplanar with the terrace's; removed: the triangle below z = 2 × the depth.
    const double x = 6.0, apex = 0.6, width = 3.0, depth = 1.6, over = 0.5;
    const double slope = 0.5 * width / (2.0 - apex);  // half-width per metre of height
    const double half_top = slope * (2.0 + over - apex);
    PrismShape s;
    s.vertices = {Vec3(x, front - over, apex), Vec3(x + half_top, front - over, 2.0 + over),
                  Vec3(x - half_top, front - over, 2.0 + over)};
    s.extrude = Vec3(0, depth + over, 0);
    SceneObject& breach = b.Add(s, "breach", "damage", 0.4);
    breach.subtract_from = {terrace1};
    breach.damage = DamageTruth{
        "removed", 0.5 * width * (2.0 - apex) * depth,
        Aabb{Vec3(x - 0.5 * width, front, apex), Vec3(x + 0.5 * width, front + depth, 2.0)}};
  }
  {
    // Cavity: a sphere centred on the façade; the hemisphere inside the terrace is removed.
    const Vec3 c(-2.0, front, 1.0);
    const double r = 0.6;
    SceneObject& cavity = b.Add(SphereShape{c, r}, "cavity", "damage", 0.4);
    cavity.subtract_from = {terrace1};
    cavity.damage =
        DamageTruth{"removed", 2.0 / 3.0 * kPi * r * r * r,
                    Aabb{Vec3(c.x() - r, front, c.z() - r), Vec3(c.x() + r, front + r, c.z() + r)}};
  }
  {
    // Ramp: a wedge of earth against the façade, 1.5 m high at the wall, 4 m long, 3 m wide.
    const double x0 = -9.0, width = 3.0, height = 1.5, length = 4.0;
    PrismShape s;
    s.vertices = {Vec3(x0, front, 0), Vec3(x0, front, height), Vec3(x0, front - length, 0)};
    s.extrude = Vec3(width, 0, 0);
    SceneObject& ramp = b.Add(s, "ramp", "damage", 0.35);
    ramp.damage = DamageTruth{"added", 0.5 * height * length * width,
                              Aabb{Vec3(x0, front - length, 0), Vec3(x0 + width, front, height)}};
  }
  b.scene().station_area = StationArea{{-12, -25}, {12, -20}, 1.6};
  return b.Finish();
}

// ---- targets --------------------------------------------------------------------------------

Result<Scene> Targets() {
  SceneBuilder b("targets");
  b.Rectangle({-20, -15, 0}, {40, 0, 0}, {0, 30, 0}, "floor", "floor", 0.3);
  b.Rectangle({-20, -15, 0}, {40, 0, 0}, {0, 0, 5}, "south wall", "wall", 0.6);
  b.Rectangle({-20, 15, 0}, {40, 0, 0}, {0, 0, 5}, "north wall", "wall", 0.6);
  b.Rectangle({-20, -15, 0}, {0, 30, 0}, {0, 0, 5}, "west wall", "wall", 0.6);
  b.Rectangle({20, -15, 0}, {0, 30, 0}, {0, 0, 5}, "east wall", "wall", 0.6);
  // Spheres at 3..15 m in three directions, at scanner height, on thin poles.
  const double ranges[4] = {3, 6, 10, 14};
  const double azimuths[3] = {15, 135, 255};
  int n = 0;
  for (double azimuth : azimuths) {
    for (int k = 0; k < 4; ++k) {
      const double radius = k % 2 == 0 ? 0.0725 : 0.1;  // 145 mm and 200 mm spheres
      const Vec3 c(ranges[k] * std::cos(azimuth * kDegree), ranges[k] * std::sin(azimuth * kDegree),
                   1.6);
      b.Sphere(c, radius, "sphere " + std::to_string(++n), "sphere target", 0.8);
      b.Cylinder({c.x(), c.y(), 0}, {c.x(), c.y(), c.z() - radius}, 0.012, false,
                 "pole " + std::to_string(n), "pole", 0.3);
    }
  }
  // Free-standing boards facing the origin (one turned 45° away), and wall targets.
  for (int k = 0; k < 3; ++k) {
    const double azimuth = 75.0 + 120.0 * k, range = 5.0 + 3.0 * k;
    const Vec3 c(range * std::cos(azimuth * kDegree), range * std::sin(azimuth * kDegree), 1.2);
    b.Box(c, {0.02, 1.0, 1.0}, RotZ(azimuth + (k == 1 ? 45.0 : 0.0)),
          "board " + std::to_string(k + 1), "board target", 0.9);
  }
  for (int k = 0; k < 4; ++k) {
    const double x = -12.0 + 8.0 * k;
    b.Rectangle({x, 15 - 0.001, 1.4}, {0.4, 0, 0}, {0, 0, 0.4},
                "wall target N" + std::to_string(k + 1), "wall target", 0.9);
    b.Rectangle({x, -15 + 0.001, 1.4}, {0.4, 0, 0}, {0, 0, 0.4},
                "wall target S" + std::to_string(k + 1), "wall target", 0.9);
  }
  b.scene().station_area = StationArea{{-1, -1}, {1, 1}, 1.6};
  return b.Finish();
}

}  // namespace

std::vector<std::string> BuiltinSceneNames() {
  return {"pipe-rack", "hall", "monument", "monument-damaged", "targets"};
}

Result<Scene> BuiltinScene(std::string_view name) {
  if (name == "pipe-rack") return PipeRack();
  if (name == "hall") return Hall();
  if (name == "monument") return Monument();
  if (name == "monument-damaged") return MonumentDamaged();
  if (name == "targets") return Targets();
  std::string known;
  for (const std::string& n : BuiltinSceneNames())
    known += (known.empty() ? "" : ", ") + n;
  return Status::NotFound("no built-in scene '" + std::string(name) + "' (built-in: " + known +
                          ")");
}

}  // namespace asbuilt::sim
