// The writing half of scene_json.hpp: scenes, stations and the truth document as JSON
// (scene_json.cpp parses them).
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "tools/simulator/scene_json.hpp"

namespace asbuilt::sim {
namespace {

using json = nlohmann::json;
constexpr double kDegree = kPi / 180.0;

json Array(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}
json Array(const Vec2& v) {
  return json::array({v.x(), v.y()});
}
json Matrix(const Mat3& m) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i)
    rows.push_back(json::array({m(i, 0), m(i, 1), m(i, 2)}));
  return json{{"matrix", rows}};
}

}  // namespace

json ScannerToJson(const ScannerSettings& s) {
  return json{{"grid", json::array({s.columns, s.rows})},
              {"azimuth_deg", json::array({s.azimuth_start_deg, s.azimuth_end_deg})},
              {"zenith_deg", json::array({s.zenith_start_deg, s.zenith_end_deg})},
              {"min_range_m", s.min_range_m},
              {"max_range_m", s.max_range_m},
              {"range_noise_a_m", s.range_noise_a_m},
              {"range_noise_b", s.range_noise_b},
              {"outlier_probability", s.outlier_probability},
              {"mixed_pixel_probability", s.mixed_pixel_probability},
              {"mixed_pixel_min_gap_m", s.mixed_pixel_min_gap_m},
              {"intensity_reference_range_m", s.intensity_reference_range_m},
              {"intensity_noise", s.intensity_noise}};
}

json StationToJson(const Station& station) {
  return json{{"name", station.name},
              {"position", Array(station.position)},
              {"rotation", Matrix(station.rotation)},
              {"scanner", ScannerToJson(station.scanner)}};
}

json DamageToJson(const DamageTruth& damage) {
  return json{{"kind", damage.kind},
              {"volume_m3", damage.volume_m3},
              {"bbox", json{{"min", Array(damage.box.min)}, {"max", Array(damage.box.max)}}}};
}

json ObjectToJson(const SceneObject& object, std::size_t id) {
  json j{{"id", id}, {"type", ShapeTypeName(object.shape)}, {"albedo", object.albedo}};
  if (!object.name.empty()) j["name"] = object.name;
  if (!object.role.empty()) j["role"] = object.role;
  if (!object.group.empty()) j["group"] = object.group;
  if (!object.subtract_from.empty()) j["subtract_from"] = object.subtract_from;
  if (object.damage) j["damage"] = DamageToJson(*object.damage);
  struct Writer {
    json& j;
    void operator()(const PlaneShape& s) const {
      j["point"] = Array(s.point);
      j["normal"] = Array(s.normal);
    }
    void operator()(const RectangleShape& s) const {
      j["corner"] = Array(s.corner);
      j["u"] = Array(s.u);
      j["v"] = Array(s.v);
    }
    void operator()(const PolygonShape& s) const {
      json vertices = json::array();
      for (const Vec3& v : s.vertices)
        vertices.push_back(Array(v));
      j["vertices"] = vertices;
    }
    void operator()(const BoxShape& s) const {
      j["center"] = Array(s.center);
      j["size"] = Array(s.size);
      j["rotation"] = Matrix(s.rotation);
    }
    void operator()(const SphereShape& s) const {
      j["center"] = Array(s.center);
      j["radius"] = s.radius;
    }
    void operator()(const CylinderShape& s) const {
      j["start"] = Array(s.start);
      j["end"] = Array(s.end);
      j["radius"] = s.radius;
      j["caps"] = s.caps;
    }
    void operator()(const ConeShape& s) const {
      j["start"] = Array(s.start);
      j["end"] = Array(s.end);
      j["start_radius"] = s.start_radius;
      j["end_radius"] = s.end_radius;
      j["caps"] = s.caps;
    }
    void operator()(const TorusShape& s) const {
      j["center"] = Array(s.center);
      j["axis"] = Array(s.axis);
      j["start_direction"] = Array(s.start_direction);
      j["major_radius"] = s.major_radius;
      j["minor_radius"] = s.minor_radius;
      j["sweep_deg"] = s.sweep / kDegree;
    }
    void operator()(const PrismShape& s) const {
      json vertices = json::array();
      for (const Vec3& v : s.vertices)
        vertices.push_back(Array(v));
      j["vertices"] = vertices;
      j["extrude"] = Array(s.extrude);
    }
    void operator()(const HeightFieldShape& s) const {
      j["origin"] = Array(s.origin);
      j["rotation"] = Matrix(s.rotation);
      j["size"] = Array(s.size);
      j["base"] = s.base;
      if (!s.explicit_heights.empty()) {
        j["heights"] = s.explicit_heights;
        return;
      }
      j["cell"] = s.cell;
      j["noise"] = json{{"amplitude", s.noise.amplitude},
                        {"wavelength", s.noise.wavelength},
                        {"octaves", s.noise.octaves},
                        {"seed", s.noise.seed}};
      json dents = json::array();
      for (const HeightFieldDent& d : s.dents)
        dents.push_back(
            json{{"center", Array(d.center)}, {"radius", Array(d.radius)}, {"depth", d.depth}});
      j["dents"] = dents;
      j["erosion"] = json{{"width", s.erosion.width}, {"depth", s.erosion.depth}};
    }
  };
  std::visit(Writer{j}, object.shape);
  return j;
}

json SceneToJson(const Scene& scene) {
  json objects = json::array();
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    objects.push_back(ObjectToJson(scene.objects[i], i));
  json j{{"name", scene.name}, {"scanner", ScannerToJson(scene.scanner)}, {"objects", objects}};
  if (scene.station_area)
    j["station_area"] = json{{"min", Array(scene.station_area->min)},
                             {"max", Array(scene.station_area->max)},
                             {"height", scene.station_area->height}};
  if (!scene.stations.empty()) {
    json stations = json::array();
    for (const Station& station : scene.stations)
      stations.push_back(StationToJson(station));
    j["stations"] = stations;
  }
  return j;
}

json TruthJson(const Scene& scene, const std::vector<Station>& stations,
               const std::vector<StationStats>& stats, const TruthInfo& info) {
  json station_list = json::array();
  for (std::size_t i = 0; i < stations.size(); ++i) {
    json s = StationToJson(stations[i]);
    s["index"] = i;
    if (i < stats.size()) {
      const StationStats& st = stats[i];
      s["stats"] = json{{"cells", st.cells},
                        {"returns", st.counters.returns},
                        {"no_returns", st.counters.no_returns},
                        {"edge_cells", st.counters.edge_cells},
                        {"mixed_pixels", st.counters.mixed_pixels},
                        {"outliers", st.counters.outliers}};
    }
    station_list.push_back(std::move(s));
  }
  // Per damage region: its truth and the cells of each station that see it (labelled with its id).
  json damage = json::array();
  for (std::size_t id = 0; id < scene.objects.size(); ++id) {
    const SceneObject& object = scene.objects[id];
    if (!object.damage) continue;
    json cells = json::array();
    for (const StationStats& st : stats)
      cells.push_back(id < st.object_cells.size() ? st.object_cells[id] : 0);
    json region = DamageToJson(*object.damage);
    region["id"] = id;
    region["name"] = object.name;
    region["cells"] = cells;
    damage.push_back(std::move(region));
  }
  return json{{"format", kTruthFormat},
              {"version", kTruthVersion},
              {"damage", damage},
              {"seed", info.seed},
              {"ptx", info.ptx_path},
              {"labels", info.labels_path.empty() ? json(nullptr) : json(info.labels_path)},
              {"label_encoding", json{{"no_return", kLabelNoReturn},
                                      {"object_id_mask", kLabelObjectMask},
                                      {"mixed_pixel_bit", 29},
                                      {"outlier_bit", 30}}},
              {"scene", SceneToJson(scene)},
              {"stations", station_list}};
}

Status WriteJsonFile(const json& document, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
  const std::string text = document.dump(1) + "\n";
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) return Status::IoError(path + ": write failed");
  return Status::Ok();
}

}  // namespace asbuilt::sim
