#include "engine/api/render_calls.hpp"

#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <utility>

namespace asbuilt::api {
namespace {

constexpr double kRadian = std::numbers::pi / 180;

std::string MiBText(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return text;
}

// An anonymous memory file the engine's renderers write their PNG into by path, so a call
// answers with exactly the bytes `asbuilt image` writes.
class MemoryFile {
 public:
  static Result<MemoryFile> Create(const char* name) {
    const int fd = ::memfd_create(name, MFD_CLOEXEC);
    if (fd < 0) return Status::IoError(std::string("memfd_create: ") + std::strerror(errno));
    return MemoryFile(fd);
  }
  MemoryFile(MemoryFile&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  MemoryFile& operator=(MemoryFile&&) = delete;
  ~MemoryFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

  Result<std::vector<std::uint8_t>> Read(std::uint64_t max_bytes) const {
    struct stat st {};
    if (::fstat(fd_, &st) != 0)
      return Status::IoError(std::string("fstat: ") + std::strerror(errno));
    const auto size = static_cast<std::uint64_t>(st.st_size);
    if (size > max_bytes)
      return Status::InvalidArgument("the image is " + MiBText(size) + ", over the limit");
    std::vector<std::uint8_t> bytes(size);
    std::uint64_t at = 0;
    while (at < size) {
      const ssize_t n = ::pread(fd_, bytes.data() + at, size - at, static_cast<off_t>(at));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return Status::IoError(std::string("read back: ") + std::strerror(errno));
      at += static_cast<std::uint64_t>(n);
    }
    return bytes;
  }

 private:
  explicit MemoryFile(int fd) : fd_(fd) {}
  int fd_ = -1;
};

Status TooLarge(bool* too_large, std::string message) {
  if (too_large) *too_large = true;
  return Status::InvalidArgument(std::move(message));
}

}  // namespace

std::uint64_t PngBound(std::uint64_t width, std::uint64_t height, std::uint64_t channels) {
  // Deflate's stored blocks add 5 bytes per 16 KiB; the filter adds a byte a row; chunks the rest.
  const std::uint64_t raw = height * (width * channels + 1);
  return raw + raw / 3000 + 4096;
}

Result<PerspectiveCamera> ViewCamera(const ViewQuery& query, const ScanInfo& scan) {
  if (query.by_angles)
    return PerspectiveCamera::Create(query.yaw_deg * kRadian, query.pitch_deg * kRadian,
                                     query.fov_deg * kRadian, query.width, query.height);
  const std::uint32_t image_width = query.image_width ? query.image_width : scan.columns;
  const std::uint32_t image_height = query.image_height ? query.image_height : scan.rows;
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  ASBUILT_ASSIGN_OR_RETURN(const EquirectProjection image,
                           EquirectProjection::Create(lattice, image_width, image_height));
  ASBUILT_ASSIGN_OR_RETURN(
      PerspectiveCamera camera,
      PerspectiveCamera::FitRegion(image, query.corner0, query.corner1, query.width, query.height));
  if (camera.width() > 65536 || camera.height() > 65536)
    return Status::InvalidArgument("the region gives a view of " + std::to_string(camera.width()) +
                                   " x " + std::to_string(camera.height()) +
                                   " pixels; at most 65536 on a side");
  return camera;
}

Result<Vec3> PickRay(const PickQuery& query, const ScanInfo& scan) {
  if (!query.by_pixel) return UnitDirection(query.direction);
  return PixelRay(scan, query.pixel);
}

Result<RenderedImage> ImageCall(const FederatedArchive& archive, const ImageQuery& query,
                                const CallBudget& budget, bool* too_large) {
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, archive.FindScan(query.scan));
  const TileStore& store = *found.store;
  const ScanInfo& scan = found.scan;
  ImageOptions options = query.options;
  const ImageSize size = options.size.width ? options.size : DefaultImageSize(scan);
  const std::uint64_t bound = PngBound(size.width, size.height, PixelBytes(options.kind));
  if (bound > budget.max_result_bytes)
    return TooLarge(too_large, "a " + std::to_string(size.width) + " x " +
                                   std::to_string(size.height) + " image may take " +
                                   MiBText(bound) + ", over the server's per-call limit of " +
                                   MiBText(budget.max_result_bytes) + "; ask for a smaller size");
  ASBUILT_ASSIGN_OR_RETURN(MemoryFile file, MemoryFile::Create("asbuilt-image"));
  options.output = file.path();
  options.memory_bytes = budget.memory_bytes;
  options.threads = budget.threads;
  ASBUILT_ASSIGN_OR_RETURN(const ImageSummary summary, RenderImage(store, scan, options, nullptr));
  RenderedImage image;
  image.size = summary.size;
  ASBUILT_ASSIGN_OR_RETURN(image.png, file.Read(budget.max_result_bytes));
  return image;
}

Result<RenderedView> ViewCall(const FederatedArchive& archive, const ViewQuery& query,
                              const CallBudget& budget, bool* too_large) {
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, archive.FindScan(query.scan));
  const TileStore& store = *found.store;
  const ScanInfo& scan = found.scan;
  ASBUILT_ASSIGN_OR_RETURN(const PerspectiveCamera camera, ViewCamera(query, scan));
  std::uint64_t bound = PngBound(camera.width(), camera.height(), PixelBytes(query.options.kind));
  if (query.pick_map)
    bound += kPickMapHeaderBytes + std::uint64_t{camera.width()} * camera.height() * 12;
  if (bound > budget.max_result_bytes)
    return TooLarge(too_large, "a " + std::to_string(camera.width()) + " x " +
                                   std::to_string(camera.height()) + " view may take " +
                                   MiBText(bound) + ", over the server's per-call limit of " +
                                   MiBText(budget.max_result_bytes));
  ASBUILT_ASSIGN_OR_RETURN(MemoryFile png, MemoryFile::Create("asbuilt-view"));
  ASBUILT_ASSIGN_OR_RETURN(MemoryFile pick, MemoryFile::Create("asbuilt-pick"));
  ViewOptions options = query.options;
  options.output = png.path();
  if (query.pick_map) options.pick_map = pick.path();
  options.memory_bytes = budget.memory_bytes;
  options.threads = budget.threads;
  ASBUILT_ASSIGN_OR_RETURN(const ViewSummary summary,
                           RenderView(store, scan, camera, options, nullptr));
  RenderedView view;
  ASBUILT_ASSIGN_OR_RETURN(view.png, png.Read(budget.max_result_bytes));
  if (query.pick_map) {
    ASBUILT_ASSIGN_OR_RETURN(view.pick_map, pick.Read(budget.max_result_bytes));
  }
  view.width = camera.width();
  view.height = camera.height();
  view.yaw_deg = camera.yaw() / kRadian;
  view.pitch_deg = camera.pitch() / kRadian;
  view.fov_deg = camera.horizontal_fov() / kRadian;
  view.pixels_with_point = summary.pixels_with_point;
  return view;
}

Result<PickResult> PickCall(const FederatedArchive& archive, const PickQuery& query) {
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, archive.FindScan(query.scan));
  ASBUILT_ASSIGN_OR_RETURN(const Vec3 ray, PickRay(query, found.scan));
  return Pick(*found.store, found.scan, ray, query.window, query.surface, query.cells_cache);
}

}  // namespace asbuilt::api
