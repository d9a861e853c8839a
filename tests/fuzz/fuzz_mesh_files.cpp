// libFuzzer target: the mesh file reader (engine/formats/mesh_file_reader.hpp) — OBJ, OFF, PLY
// (ascii and binary) and STL (ascii and binary) — on arbitrary bytes, the first byte choosing the
// format. Bad input must come back as a Status, and every triangle must name vertices it has.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "engine/formats/mesh_file_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace asbuilt;
  if (size < 1) return 0;
  constexpr MeshFileFormat kFormats[] = {MeshFileFormat::kObj, MeshFileFormat::kOff,
                                         MeshFileFormat::kPly, MeshFileFormat::kStl};
  const MeshFileFormat format = kFormats[data[0] % 4];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto mesh = ParseMeshFile(bytes, format, "fuzz");
  if (!mesh.ok()) return 0;
  for (const auto& t : mesh->triangles)
    for (const std::uint32_t v : t)
      if (v >= mesh->vertices.size()) std::abort();
  return 0;
}
