// E57FileWriter: scans out as an ASTM E2807 (E57) file, streamed to an OutputFile in bounded
// memory, one data3D entry per scan.
//
// Owns the layout (section numbers of ASTM E2807-11):
// - pages of 1024 bytes with their CRC-32C (§6, through E57PageWriter); the 48-byte file header
//   in page 0 (§6: "ASTM-E57", version 1.0, physical length, XML offset and length, page size),
//   patched when the file is finished;
// - per scan a CompressedVector binary section (§9.9-9.11) starting on a page: its 32-byte
//   header (section id 1, logical length, first data packet; no index packet), then data packets
//   of at most 64 KiB (type 1, one buffer per bytestream, lengths a multiple of 4) with the
//   default bit-pack codec (§9.11): one continuous bit stream per field, values stored as
//   (raw − minimum) in bit_width(maximum − minimum) bits, least significant bit first. Packets
//   hold a multiple of 64 records, so every stream's buffer is whole 8-byte words; the last
//   stream bytes of a scan are padded to the field's word (1, 2, 4 or 8 bytes), as libE57Format
//   reads them;
// - the fields: cartesianX/Y/Z as ScaledInteger with the archive's quantum as scale (range: the
//   expected box plus a metre), intensity Integer 0..65535, colorRed/Green/Blue Integer 0..255
//   when the scan has colour, rowIndex/columnIndex Integer for structured scans, then the
//   scan's extra fields (E57ScanFields::extra: Integer of their limits, or Float);
// - the XML section after the last binary section (§8-9): e57Root with formatName, guid, version,
//   creationDateTime (GPS seconds); per scan a data3D Structure with guid, name, description,
//   pose (rotation quaternion w x y z, translation: world ← scanner), indexBounds (structured),
//   cartesianBounds (of the records written), intensityLimits, colorLimits and points
//   (fileOffset, recordCount, prototype, empty codecs = bit-pack);
// - per image (BeginImage / ImageBytes / EndImage, streamed; ASTM E2807 §9.6 and the images2D
//   schema) a Blob binary section (16-byte header: section id 0, logical length) holding the
//   JPEG or PNG bytes as given, and an images2D Structure: guid, name, associatedData3DGuid,
//   pose, and the <kind>Representation with its jpegImage/pngImage Blob, imageWidth,
//   imageHeight and its numbers (focalLength, pixelWidth, ... as Float). WriteScanImages writes
//   the images an archive kept for a scan (storage/image_blob.hpp) so that E57 → archive → E57
//   keeps them.
// Thread-safety: one thread at a time (it writes to one OutputFile).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/formats/e57_page_writer.hpp"
#include "engine/formats/output_file.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// A per-point field after the lattice indices (the standard's returnIndex, returnCount,
// timeStamp ...): an Integer of the given limits, or a double-precision Float.
struct E57ExtraField {
  std::string name;
  bool is_double = false;
  std::int64_t minimum = 0, maximum = 0;  // Integer
};

struct E57ScanFields {
  std::string name, guid, description;  // guid: a fresh one when empty
  std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // world ← scanner
  double quantum = 1e-4;           // the coordinates' step: the ScaledInteger scale
  std::array<double, 6> bounds{};  // scanner-frame box the points are expected in
  bool colour = false;
  std::uint32_t rows = 0, columns = 0;  // a structured scan's lattice; 0: unstructured
  std::vector<E57ExtraField> extra;
};

struct E57Point {
  double position[3] = {0, 0, 0};  // scanner frame
  std::uint16_t intensity = 0;     // 0..65535
  std::array<std::uint8_t, 3> rgb{0, 0, 0};
  std::uint32_t row = 0, column = 0;  // lattice cell (structured scans)
  // E57ScanFields::extra's values in order: an Integer's value, a Float's IEEE bits.
  const std::int64_t* extra = nullptr;
};

// An images2D entry: an image file's bytes (never decoded) and what E57 says of them.
struct E57ImageFields {
  std::string name, guid;  // guid: a fresh one when empty
  // The data3D it belongs to; empty: the scan begun last (none when there is none).
  std::string associated_scan_guid;
  std::vector<double> pose;                // rotation w x y z, translation x y z; empty: none
  std::string representation = "pinhole";  // pinhole, spherical, cylindrical, visualReference
  std::string encoding = "jpeg";           // jpeg or png
  std::uint64_t width = 0, height = 0;
  std::vector<std::pair<std::string, double>> parameters;  // focalLength, pixelWidth, ...
};

// "{xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx}", random (RFC 4122 version 4).
std::string NewE57Guid();

class E57FileWriter {
 public:
  // REQUIRES: `out` is empty and outlives the writer.
  explicit E57FileWriter(OutputFile& out);

  // The file header (to be patched). kUnsupported when `out` cannot be patched.
  Status Begin();
  // kInvalidArgument when the scan's box (plus a metre) does not fit 52-bit integers of its
  // quantum.
  Status BeginScan(const E57ScanFields& scan);
  // kInvalidArgument naming the file when the point lies outside the declared coordinate range
  // or its cell outside the lattice.
  Status Point(const E57Point& point);
  Status EndScan();
  // An image of `bytes` bytes, given by ImageBytes in any number of runs; kInvalidArgument for an
  // unknown representation or encoding, or (EndImage) when the runs do not add up to `bytes`.
  // REQUIRES: no scan or image open.
  Status BeginImage(const E57ImageFields& image, std::uint64_t bytes);
  Status ImageBytes(std::span<const std::uint8_t> bytes);
  Status EndImage();
  // The XML section, the last page and the file header. REQUIRES: no scan or image open.
  Status Finish();

 private:
  struct Field {
    std::string name, prototype;  // the prototype's XML element
    std::int64_t minimum = 0;
    int bits = 0;
    std::vector<std::uint8_t> bytes;  // this packet's part of the stream
    std::uint64_t pending = 0;        // bits not yet a whole byte (fewer than 8)
    int pending_bits = 0;
    void Push(std::int64_t value);
  };
  struct Box {
    double lo[3], hi[3];
  };
  // An Integer field, or a ScaledInteger one where `extra` holds its scale and offset.
  void AddIntegerField(const std::string& name, std::int64_t minimum, std::int64_t maximum,
                       const std::string& extra = "");
  Status WritePacket(bool last);
  std::string ScanXml() const;
  std::string ImageXml() const;

  OutputFile& out_;
  E57PageWriter pages_;
  std::string guid_;
  std::vector<std::string> scans_xml_, images_xml_;
  // The open image: its fields, blob section start, bytes declared and given.
  E57ImageFields image_;
  std::uint64_t image_start_ = 0, image_bytes_ = 0, image_given_ = 0;
  // The open scan.
  E57ScanFields scan_;
  std::vector<Field> fields_;
  std::uint64_t section_start_ = 0, data_start_ = 0, records_ = 0, packet_records_ = 0,
                in_packet_ = 0;
  std::int64_t raw_min_ = 0, raw_max_ = 0;
  Box box_{};
};

// Every image `scan` keeps in the archive (ScanInfo::images marked stored) into `writer` as an
// images2D entry associated with the scan begun last, its bytes read chunk by chunk from
// `snapshot` (kCorruption from storage/image_blob.hpp when they are not all there).
// REQUIRES: no scan or image open in `writer`.
Status WriteScanImages(const ReadSnapshot& snapshot, const ScanInfo& scan, E57FileWriter& writer);
// The same through a snapshot of its own, closed before returning.
Status WriteScanImages(const TileStore& store, const ScanInfo& scan, E57FileWriter& writer);

}  // namespace asbuilt
