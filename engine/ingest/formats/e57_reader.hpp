// E57 files (ASTM E2807) as point readers: one PointReader per data3D scan.
//
// Owns: opening a file (physical layer, XML section read and parsed), and the meaning of a scan's
// fields for ingest:
//   - coordinates: cartesianX/Y/Z, else sphericalRange/Azimuth/Elevation (x = r cos e cos a,
//     y = r cos e sin a, z = r sin e), in the scan's own frame; the pose (quaternion + translation)
//     is the viewpoint (CloudHeader::sensor_frame);
//   - no return: cartesianInvalidState / sphericalInvalidState 1 (direction only) or 2, or a NaN
//     coordinate; an infinite one is bad input;
//   - intensity: (v − lo) / (hi − lo) with intensityLimits, else the prototype field's limits
//     (integers; floats only when both limits are given), else a float handed on as stored;
//     isIntensityInvalid 1 gives 0;
//   - colour: colorRed/Green/Blue scaled by colorLimits (else the fields' integer limits) to
//     0..255; isColorInvalid 1 gives black;
//   - structured scans: rowIndex and columnIndex both in the prototype and a known grid
//     (indexBounds, else the index fields' limits) make the reader `indexed`: grid column =
//     columnIndex − columnMinimum, grid row = rowIndex − rowMinimum; an index outside the bounds
//     is bad input.
// Other fields (normals, time stamps, return indices, extensions) are never read. Image blobs
// (images2D) are read as they are, never decoded (ReadImage).
// Errors are kBadInput naming the file, the scan and the byte or page.
// Thread-safety: E57File is immutable once open and may be shared; each reader follows
// PointReader's rules.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>

#include "engine/ingest/formats/e57_pages.hpp"
#include "engine/ingest/formats/e57_xml.hpp"
#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

class E57File {
 public:
  // `max_xml_bytes` bounds the XML section read into memory (kBadInput when it is larger).
  static Result<std::shared_ptr<const E57File>> Open(const std::string& path,
                                                     const std::string& name,
                                                     std::uint64_t max_xml_bytes);

  const E57Document& document() const { return document_; }
  const E57PagedFile& pages() const { return *pages_; }
  const std::string& name() const { return pages_->name(); }

  // A reader of scan `index` (REQUIRES: index < document().scans.size()). kBadInput when the
  // scan's fields cannot make points (no coordinates, a String coordinate, ...).
  static Result<std::unique_ptr<PointReader>> OpenScan(std::shared_ptr<const E57File> file,
                                                       std::size_t index);

  // The bytes of `image`'s blob (one of document().images with an encoding), handed to `each` in
  // runs of at most `chunk_bytes`, every page's checksum verified. kBadInput naming the file,
  // the byte and the image when its blob section's header is not a blob of that length.
  Status ReadImage(const E57Image& image, std::size_t chunk_bytes,
                   const std::function<Status(std::span<const std::uint8_t>)>& each) const;

 private:
  E57File() = default;
  std::unique_ptr<E57PagedFile> pages_;
  E57Document document_;
};

}  // namespace asbuilt
