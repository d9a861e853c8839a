#include "algorithms/visitor_table.hpp"

#include "algorithms/grid_mesh.hpp"
#include "algorithms/mixed_pixels.hpp"
#include "algorithms/normals.hpp"
#include "algorithms/smoothing.hpp"

namespace asbuilt {

std::span<const VisitorEntry> AlgorithmVisitors() {
  // Built on first use, not at static initialisation: the entries live in other files.
  static const VisitorEntry kVisitors[] = {
      SmoothVisitorEntry(),
      NormalsVisitorEntry(),
      GridMeshVisitorEntry(),
      MixedPixelVisitorEntry(),
  };
  return kVisitors;
}

}  // namespace asbuilt
