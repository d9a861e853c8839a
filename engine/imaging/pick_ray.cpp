#include "engine/imaging/pick_ray.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "engine/imaging/image_render.hpp"
#include "index/perspective.hpp"

namespace asbuilt {
namespace {

constexpr double kRadian = std::numbers::pi / 180;

std::string_view PickImageName(PickImage image) {
  switch (image) {
    case PickImage::kEquirect:
      return "equirect";
    case PickImage::kMercator:
      return "mercator";
    case PickImage::kView:
      return "view";
  }
  return "?";
}

}  // namespace

Result<PickImage> ParsePickImage(std::string_view name) {
  if (name == "equirect") return PickImage::kEquirect;
  if (name == "mercator") return PickImage::kMercator;
  if (name == "view") return PickImage::kView;
  return Status::InvalidArgument("image '" + std::string(name) +
                                 "' is not equirect, mercator or view");
}

Result<Vec3> PixelRay(const ScanInfo& scan, const PixelRaySpec& spec) {
  const bool sized = spec.width != 0 || spec.height != 0;
  if (sized && (spec.width == 0 || spec.height == 0))
    return Status::InvalidArgument("an image size needs both a width and a height");
  const ImageSize default_size = DefaultImageSize(scan);
  const std::uint32_t width = sized ? spec.width : default_size.width;
  const std::uint32_t height = sized ? spec.height : default_size.height;
  const std::string name(PickImageName(spec.image));
  if (!(spec.u >= 0 && spec.u < width && spec.v >= 0 && spec.v < height))
    return Status::InvalidArgument(
        "pixel " + std::to_string(spec.u) + "," + std::to_string(spec.v) + " is outside the " +
        std::to_string(width) + " x " + std::to_string(height) + " " + name + " image");
  const PixelPos centre{spec.u + 0.5, spec.v + 0.5};
  if (spec.image == PickImage::kView) {
    if (!sized) return Status::InvalidArgument("a pixel of a view needs the view's size");
    ASBUILT_ASSIGN_OR_RETURN(
        const PerspectiveCamera camera,
        PerspectiveCamera::Create(spec.yaw_deg * kRadian, spec.pitch_deg * kRadian,
                                  spec.fov_deg * kRadian, width, height));
    return camera.RayAt(centre);
  }
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  if (spec.image == PickImage::kEquirect) {
    ASBUILT_ASSIGN_OR_RETURN(const EquirectProjection image,
                             EquirectProjection::Create(lattice, width, height));
    return UnitDirection(image.AnglesAt(centre));
  }
  ASBUILT_ASSIGN_OR_RETURN(const MercatorProjection image,
                           MercatorProjection::Create(lattice, width, height));
  return UnitDirection(image.AnglesAt(centre));
}

}  // namespace asbuilt
