#include "algorithms/model/construct/ports.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <type_traits>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

Port MakePort(const V& point, const V& direction, double diameter) {
  return Port{A(point), A(direction.normalized()), diameter};
}

std::vector<Port> Ports(const PipeFeature& pipe) {
  const V axis = (E(pipe.end) - E(pipe.start)).normalized();
  return {MakePort(E(pipe.start), -axis, pipe.outer_diameter),
          MakePort(E(pipe.end), axis, pipe.outer_diameter)};
}

std::vector<Port> Ports(const ElbowFeature& elbow) {
  const V n = E(elbow.normal).normalized(), d0 = E(elbow.start_dir).normalized();
  const V d1 = Eigen::AngleAxisd(elbow.angle, n) * d0;
  const V c = E(elbow.centre);
  return {MakePort(c + elbow.bend_radius * d0, -n.cross(d0), elbow.outer_diameter),
          MakePort(c + elbow.bend_radius * d1, n.cross(d1), elbow.outer_diameter)};
}

std::vector<Port> Ports(const TeeFeature& tee) {
  const V run = (E(tee.run_end) - E(tee.run_start)).normalized();
  const V branch = E(tee.branch_end) - E(tee.branch_origin);
  return {MakePort(E(tee.run_start), -run, tee.run_diameter),
          MakePort(E(tee.run_end), run, tee.run_diameter),
          MakePort(E(tee.branch_end), branch, tee.branch_diameter)};
}

std::vector<Port> Ports(const ReducerFeature& reducer) {
  const V axis = (E(reducer.end) - E(reducer.start)).normalized();
  const V end = E(reducer.end) + reducer.eccentric_offset * E(reducer.offset_dir);
  return {MakePort(E(reducer.start), -axis, reducer.start_diameter),
          MakePort(end, axis, reducer.end_diameter)};
}

std::vector<Port> Ports(const CapFeature& cap) {
  return {MakePort(E(cap.base), -E(cap.direction), cap.outer_diameter)};
}

std::vector<Port> Ports(const FlangeFeature& flange) {
  const V d = E(flange.direction).normalized();
  std::vector<Port> ports = {MakePort(E(flange.face), -d, flange.bore_diameter)};
  if (flange.kind == FlangeKind::kBlind) return ports;
  const double reach =
      flange.thickness + (flange.kind == FlangeKind::kWeldNeck ? flange.hub_length : 0);
  ports.push_back(MakePort(E(flange.face) + reach * d, d, flange.bore_diameter));
  return ports;
}

template <typename T>
std::vector<Port> Ports(const T&) {
  return {};
}

}  // namespace

std::vector<Port> FeaturePorts(const Feature& feature) {
  return std::visit([](const auto& geometry) { return Ports(geometry); }, feature.geometry);
}

bool PortsMeet(const Port& a, const Port& b, double distance, double angle_radians) {
  if ((E(a.point) - E(b.point)).norm() > distance) return false;
  if (std::abs(a.diameter - b.diameter) > distance) return false;
  return E(a.direction).dot(-E(b.direction)) >= std::cos(angle_radians);
}

}  // namespace asbuilt
