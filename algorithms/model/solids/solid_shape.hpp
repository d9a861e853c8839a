// Internal to asbuilt_model_solids, included only by its .cpp files (never by a public header):
// the OpenCASCADE shape behind a Solid, and the pieces the target's files share.
// Thread-safety: as Solid.
#pragma once

#include <Standard_Failure.hxx>
#include <TopoDS_Shape.hxx>
#include <memory>
#include <string>

#include "algorithms/model/solids/solid.hpp"

namespace asbuilt {

struct Solid::Shape {
  TopoDS_Shape shape;
};

inline Solid SolidOf(TopoDS_Shape shape) {
  return Solid(std::make_shared<const Solid::Shape>(Solid::Shape{std::move(shape)}));
}

// The Solid of `shape` when it passes Solid::Check, else kUnsupported naming `feature`.
Result<Solid> FinishSolid(const Feature& feature, TopoDS_Shape shape);

// What an OCCT exception says ("Standard_DomainError: gp_Dir() - input vector has zero norm").
inline std::string OcctMessage(const Standard_Failure& failure) {
  const char* text = failure.GetMessageString();
  return std::string(failure.DynamicType()->Name()) +
         (text && *text ? std::string(": ") + text : "");
}

}  // namespace asbuilt
