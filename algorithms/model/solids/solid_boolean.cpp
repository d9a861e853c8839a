// MakeSolid for Boolean features (seed 000 §5.3.1): union, difference or intersection of the
// operands' solids by OCCT's Boolean operations (BRepAlgoAPI), nested Booleans made first.
#include <BRepAlgoAPI_Common.hxx>
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepAlgoAPI_Fuse.hxx>
#include <TopTools_ListOfShape.hxx>
#include <algorithm>
#include <vector>

#include "algorithms/model/solids/solid_shape.hpp"

namespace asbuilt {

namespace {

constexpr int kMaxNesting = 64;

Result<Solid> MakeNested(const Feature& feature, const FeatureLookup& lookup,
                         std::vector<std::uint64_t>& path);

const char* OpName(BooleanOp op) {
  switch (op) {
    case BooleanOp::kUnion:
      return "union";
    case BooleanOp::kDifference:
      return "difference";
    case BooleanOp::kIntersection:
      return "intersection";
  }
  return "?";
}

// `op` of `first` with `tools` (a union or difference takes all tools at once; an intersection of
// several is taken pairwise, so that it keeps what lies in every operand).
Result<TopoDS_Shape> Apply(BooleanOp op, const TopoDS_Shape& first,
                           const std::vector<TopoDS_Shape>& tools) {
  auto run = [](BRepAlgoAPI_BooleanOperation& algorithm, const TopoDS_Shape& object,
                const std::vector<TopoDS_Shape>& with) -> Result<TopoDS_Shape> {
    TopTools_ListOfShape arguments, tool_list;
    arguments.Append(object);
    for (const TopoDS_Shape& tool : with)
      tool_list.Append(tool);
    algorithm.SetArguments(arguments);
    algorithm.SetTools(tool_list);
    algorithm.SetRunParallel(false);
    algorithm.Build();
    if (algorithm.HasErrors() || !algorithm.IsDone())
      return Status::Unsupported("OCCT's Boolean operation failed");
    return algorithm.Shape();
  };
  if (op == BooleanOp::kUnion) {
    BRepAlgoAPI_Fuse fuse;
    return run(fuse, first, tools);
  }
  if (op == BooleanOp::kDifference) {
    BRepAlgoAPI_Cut cut;
    return run(cut, first, tools);
  }
  TopoDS_Shape result = first;
  for (const TopoDS_Shape& tool : tools) {
    BRepAlgoAPI_Common common;
    ASBUILT_ASSIGN_OR_RETURN(result, run(common, result, {tool}));
  }
  return result;
}

Result<Solid> MakeBoolean(const Feature& feature, const BooleanFeature& boolean,
                          const FeatureLookup& lookup, std::vector<std::uint64_t>& path) {
  const std::string what = DescribeFeature(feature);
  if (boolean.operands.size() < 2)
    return Status::InvalidArgument(what + ": a " + OpName(boolean.op) +
                                   " needs at least 2 operands (has " +
                                   std::to_string(boolean.operands.size()) + ")");
  if (path.size() >= kMaxNesting)
    return Status::InvalidArgument(what + ": Booleans nest deeper than " +
                                   std::to_string(kMaxNesting));
  path.push_back(feature.id);
  std::vector<TopoDS_Shape> shapes;
  for (const std::uint64_t id : boolean.operands) {
    if (std::find(path.begin(), path.end(), id) != path.end())
      return Status::InvalidArgument(what + ": operand " + std::to_string(id) +
                                     " contains this Boolean (a cycle)");
    const Feature* operand = lookup ? lookup(id) : nullptr;
    if (!operand)
      return Status::InvalidArgument(what + ": operand " + std::to_string(id) +
                                     " is not in the model");
    auto solid = MakeNested(*operand, lookup, path);
    if (!solid.ok()) return solid.status().WithContext(what + ": operand");
    shapes.push_back(solid->shape().shape);
  }
  path.pop_back();
  const std::vector<TopoDS_Shape> tools(shapes.begin() + 1, shapes.end());
  auto result = Apply(boolean.op, shapes.front(), tools);
  if (!result.ok()) return result.status().WithContext(what + ": " + OpName(boolean.op));
  Solid solid = SolidOf(*result);
  if (solid.SolidCount() == 0 || !(solid.Volume() > 0))
    return Status::Unsupported(what + ": the " + OpName(boolean.op) +
                               " of its operands is empty (they do not overlap)");
  return FinishSolid(feature, std::move(*result));
}

Result<Solid> MakeNested(const Feature& feature, const FeatureLookup& lookup,
                         std::vector<std::uint64_t>& path) {
  if (const auto* boolean = std::get_if<BooleanFeature>(&feature.geometry)) {
    try {
      return MakeBoolean(feature, *boolean, lookup, path);
    } catch (const Standard_Failure& failure) {
      return Status::Unsupported(DescribeFeature(feature) +
                                 ": OCCT failed: " + OcctMessage(failure));
    } catch (const std::exception& failure) {
      return Status::Unsupported(DescribeFeature(feature) + ": " + failure.what());
    }
  }
  return MakeSolid(feature);
}

}  // namespace

Result<Solid> MakeSolid(const Feature& feature, const FeatureLookup& lookup) {
  std::vector<std::uint64_t> path;
  return MakeNested(feature, lookup, path);
}

Result<Solid> MakeSolid(const Feature& feature, std::span<const Feature> model) {
  return MakeSolid(feature, [model](std::uint64_t id) -> const Feature* {
    for (const Feature& f : model)
      if (f.id == id) return &f;
    return nullptr;
  });
}

}  // namespace asbuilt
