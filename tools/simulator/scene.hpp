// Scene model of the scanner simulator: objects (a shape, a reflectance and truth labels), the
// scanner settings (angular grid, range limits, noise model), stations (scanner poses) and the
// rule that places N stations in a scene.
//
// Owns: the value types every other simulator file passes around, the shape dispatch
// (IntersectShape, ShapeBounds, ShapeTypeName) and PlaceStations.
// Thread-safety: plain values; a Scene is read-only while simulated and may be shared by threads.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/geometry.hpp"
#include "tools/simulator/heightfield.hpp"
#include "tools/simulator/prism.hpp"
#include "tools/simulator/slab_model.hpp"
#include "tools/simulator/torus.hpp"

namespace asbuilt::sim {

using Shape = std::variant<PlaneShape, RectangleShape, PolygonShape, BoxShape, SphereShape,
                           CylinderShape, ConeShape, TorusShape, HeightFieldShape, PrismShape>;

// Validates the shape's parameters and computes its derived fields.
Status PrepareShape(Shape& shape);
bool IntersectShape(const Shape& shape, const Ray& ray, double tmin, double tmax, Hit& hit);
// nullopt for an unbounded shape (the infinite plane).
std::optional<Aabb> ShapeBounds(const Shape& shape);
// The scene-JSON "type" of the shape: "plane", "rectangle", "polygon", "box", "sphere",
// "cylinder", "cone", "torus", "heightfield", "prism".
const char* ShapeTypeName(const Shape& shape);

// The truth of one damage region of a scene: material removed (a subtracting object) or added
// (a new solid), with its exact volume and the box that bounds the changed material, as the
// scene's author computed them analytically (the simulator cannot for a general scene).
struct DamageTruth {
  std::string kind;  // "removed" | "added"
  double volume_m3 = 0;
  Aabb box;
};

struct SceneObject {
  std::string name;     // free text, e.g. "pipe NPS 8 run 2"
  std::string role;     // what it models, for later checks: "pipe", "elbow", "flange", "wall", ...
  std::string group;    // objects that form one item share it (the three plates of an I-beam)
  double albedo = 0.5;  // diffuse reflectance at the scanner's wavelength, 0..1
  Shape shape;
  // Non-empty: this object is a cutter (csg.hpp) removing its volume from these objects (by
  // index); it is seen only where it lies inside one of them.
  std::vector<std::uint32_t> subtract_from;
  std::optional<DamageTruth> damage;  // set on the objects that are a scene's known damage
};

// Everything about how one scan is measured. Defaults model a phase-based scanner such as the
// ones of seed 000 §1 ("50–120 m"): 80 m range, σ(r) = 0.5 mm + 0.1 mm/m · r.
struct ScannerSettings {
  // Angular grid (seed 000 §3.1: columns ↔ azimuth θ, rows ↔ zenith φ). Cell centres are
  // θ_c = az0 + (c + ½)(az1 - az0)/columns and φ_r = ze0 + (r + ½)(ze1 - ze0)/rows; row 0 is the
  // top (smallest zenith). The 360° × 300° field of a phase scanner whose mirror sweeps 300° is
  // zenith 0°..150° over the full azimuth.
  std::uint32_t columns = 1440;
  std::uint32_t rows = 600;
  double azimuth_start_deg = 0;
  double azimuth_end_deg = 360;
  double zenith_start_deg = 0;
  double zenith_end_deg = 150;
  double min_range_m = 0.6;  // closer surfaces block the beam but give no return
  double max_range_m = 80;
  // Range noise: Gaussian with σ(r) = a + b·r.
  double range_noise_a_m = 0.0005;
  double range_noise_b = 0.0001;  // m per m of range
  // Random outliers: a returned cell (not a mixed pixel) reports a range uniform in
  // [min_range, max_range] with this probability.
  double outlier_probability = 0.0005;
  // Mixed pixels: at a depth edge the return lies between the two surfaces with this probability.
  double mixed_pixel_probability = 0.3;
  // A depth edge: the range to a neighbouring cell's hit differs by more than
  // gap + 2·r·δ·tan(α) (δ the angular step, α the incidence angle, capped at 85°), i.e. more than
  // a continuous surface at that slope could produce.
  double mixed_pixel_min_gap_m = 0.05;
  // Intensity = albedo·cos(incidence)/(1 + (r/r_ref)²) + N(0, σ_I), clamped to [0, 1].
  double intensity_reference_range_m = 25;
  double intensity_noise = 0.01;

  Status Validate() const;
  double AzimuthStepRad() const;
  double ZenithStepRad() const;
  bool FullCircle() const;  // the azimuth range wraps: column 0 neighbours the last column
  std::uint64_t Cells() const { return std::uint64_t{columns} * rows; }
};

struct Station {
  std::string name;
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  // world ← scanner
  ScannerSettings scanner;
};

// Where PlaceStations may put stations: a horizontal rectangle at a fixed height.
struct StationArea {
  Vec2 min = Vec2::Zero();
  Vec2 max = Vec2::Zero();
  double height = 1.6;
};

struct Scene {
  std::string name;
  std::vector<SceneObject> objects;
  ScannerSettings scanner;  // defaults for its stations
  std::optional<StationArea> station_area;
  std::vector<Station> stations;  // stations the scene suggests (possibly none)
  // The scene's undamaged solid as stacked slabs, where a built-in scene has one
  // (monument-damaged): the model M^S a scan of the damage updates. Not carried by scene JSON.
  std::optional<SlabModel> model;
};

// N stations for `scene`: the scene's own first N stations when it has that many (with the
// scanner settings they were loaded with), else an nx × ny lattice of cell centres over the
// station area (nx·ny ≥ N, aspect following the area, row-major, the first N) measuring with
// `settings`, each turned by 23°·index about the vertical so that poses are not all alike.
Result<std::vector<Station>> PlaceStations(const Scene& scene, int count,
                                           const ScannerSettings& settings);

// N stations on a circle around the scene's bounded objects (planes, which have no bounds, are
// left out: the monument's ground), as surveyors place them around a free-standing structure
// rather than in a row before one face: centred on the objects' horizontal box, of radius its
// half diagonal + `margin_m`, the first on the −y side (the monument's front), spaced 360°/N,
// at the station area's height (1.6 m without one), each turned like PlaceStations'. A scene
// option (`simulate --layout around`); kInvalidArgument for N < 1 or no bounded object.
Result<std::vector<Station>> PlaceStationsAround(const Scene& scene, int count,
                                                 const ScannerSettings& settings,
                                                 double margin_m = 6.0);

}  // namespace asbuilt::sim
