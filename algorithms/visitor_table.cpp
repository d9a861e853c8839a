#include "algorithms/visitor_table.hpp"

#include "algorithms/grid_mesh.hpp"
#include "algorithms/normals.hpp"
#include "algorithms/smoothing.hpp"

namespace asbuilt {
namespace {

constexpr VisitorEntry kVisitors[] = {
    {"smooth",
     "moving robust estimate (seed 000 eq. 4.1): quadratic surface by IRLS with Tukey's "
     "bi-weight (eq. 4.2), the Lorentzian or least squares; writes layer `smoothed`",
     MakeSmoothVisitor},
    {"normals",
     "PCA normals facing the scanner with planarity confidence k_p (seed 001 eq. 4.2); writes "
     "layer `normals`",
     MakeNormalsVisitor},
    {"mesh",
     "grid mesh of the scan lattice (seed 000 §4.2): quads split along the shorter diagonal, "
     "triangles across depth discontinuities left out; writes mesh layer `mesh`",
     MakeGridMeshVisitor},
};

}  // namespace

std::span<const VisitorEntry> AlgorithmVisitors() {
  return kVisitors;
}

}  // namespace asbuilt
