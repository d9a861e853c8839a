#include "tools/cluster/cluster_spec.hpp"

#include <charconv>

namespace asbuilt::cluster {

Result<ClusterSpec> ParseClusterSpec(const std::string& text) {
  ClusterSpec spec;
  if (text == "mpi") return spec;
  constexpr std::string_view kLocal = "local:";
  if (text.rfind(kLocal, 0) == 0) {
    const char* first = text.data() + kLocal.size();
    const char* last = text.data() + text.size();
    const auto parsed = std::from_chars(first, last, spec.workers);
    if (first != last && parsed.ec == std::errc() && parsed.ptr == last && spec.workers >= 1 &&
        spec.workers <= 1024) {
      spec.kind = ClusterSpec::Kind::kLocal;
      return spec;
    }
  }
  return Status::InvalidArgument("--cluster '" + text +
                                 "': expected local:N (N workers on this machine, 1..1024) or "
                                 "mpi (a rank of a job started by mpirun)");
}

}  // namespace asbuilt::cluster
