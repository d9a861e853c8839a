#include "engine/ingest/formats/e57_reader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "engine/ingest/formats/e57_vector.hpp"

namespace asbuilt {
namespace {

// What each selected bytestream means to ingest.
enum Role : int {
  kX,
  kY,
  kZ,
  kInvalidState,
  kIntensity,
  kIntensityInvalid,
  kRed,
  kGreen,
  kBlue,
  kColourInvalid,
  kRow,
  kColumn,
  kRoles
};

// A linear map of a field's values to 0..1.
struct Normaliser {
  double low = 0, high = 1;
  double operator()(double v) const { return (v - low) / (high - low); }
};

// The value range of an integer field (scaled when it is a ScaledInteger).
std::pair<double, double> FieldRange(const E57Field& field) {
  double low = static_cast<double>(field.minimum), high = static_cast<double>(field.maximum);
  if (field.type == E57FieldType::kScaledInteger) {
    low = low * field.scale + field.offset;
    high = high * field.scale + field.offset;
    if (low > high) std::swap(low, high);
  }
  return {low, high};
}

void PutU64(std::string& out, std::uint64_t v) {
  char bytes[8];
  std::memcpy(bytes, &v, 8);
  out.append(bytes, 8);
}

class E57ScanReader final : public PointReader {
 public:
  E57ScanReader(std::shared_ptr<const E57File> file, std::size_t index)
      : file_(std::move(file)), scan_(file_->document().scans[index]) {
    what_ = "data3D/" + std::to_string(index) + " points";
  }

  Status Init() {
    where_ = file_->name() + ": XML byte " + std::to_string(scan_.xml_offset) + ": /data3D/" +
             std::to_string(scan_.index);
    roles_.fill(-1);
    ASBUILT_RETURN_IF_ERROR(UseCoordinates());
    ASBUILT_RETURN_IF_ERROR(Use(kIntensity, "intensity"));
    ASBUILT_RETURN_IF_ERROR(Use(kIntensityInvalid, "isIntensityInvalid"));
    const bool colour = scan_.FieldIndex("colorRed") >= 0 && scan_.FieldIndex("colorGreen") >= 0 &&
                        scan_.FieldIndex("colorBlue") >= 0;
    if (colour) {
      ASBUILT_RETURN_IF_ERROR(Use(kRed, "colorRed"));
      ASBUILT_RETURN_IF_ERROR(Use(kGreen, "colorGreen"));
      ASBUILT_RETURN_IF_ERROR(Use(kBlue, "colorBlue"));
      ASBUILT_RETURN_IF_ERROR(Use(kColourInvalid, "isColorInvalid"));
    }
    ASBUILT_RETURN_IF_ERROR(UseLattice());
    header_.points = scan_.record_count;
    header_.viewpoint = scan_.PoseMatrix();
    header_.sensor_frame = true;
    header_.has_intensity = roles_[kIntensity] >= 0;
    header_.has_colour = colour;
    header_.invalid_reason = "marked invalid or without coordinates";
    SetLimits();
    UseAttributes();
    return OpenStreams();
  }

  bool SetIndicesOnly(bool on) override {
    if (header_.lattice != Lattice::kIndexed) return false;
    indices_only_ = on;
    return true;
  }

  Status Rewind() override {
    full_->Rewind();
    if (indices_) indices_->Rewind();
    return Status::Ok();
  }

  std::uint64_t data_bytes() const override {
    return full_->section_end() - full_->section_begin();
  }
  std::uint64_t data_offset() const override { return full_->section_begin(); }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    E57VectorReader& reader = indices_only_ ? *indices_ : *full_;
    if (reader.records_left() == 0) return false;
    const std::uint64_t bits = std::max<std::uint64_t>(1, indices_only_ ? 64 : record_bits_);
    // A chunk of max_bytes of the file, and at most max_bytes / 16 records: a decoded point takes
    // some 60 bytes, so narrow records must not make a batch many times the chunk.
    const std::uint64_t records =
        std::min({reader.records_left(), std::max<std::uint64_t>(1, max_bytes * 8 / bits),
                  std::max<std::uint64_t>(1, max_bytes / 16)});
    chunk.first_index = reader.next_record();
    chunk.count = records;
    chunk.first_offset = reader.position();
    ASBUILT_RETURN_IF_ERROR(reader.Read(records, runs_));
    chunk.end_offset = reader.position();
    std::size_t total = 1;
    for (const E57BitRun& run : runs_)
      total += 16 + run.bytes.size();
    chunk.bytes.clear();
    chunk.bytes.reserve(total);
    chunk.bytes.push_back(indices_only_ ? 1 : 0);
    for (const E57BitRun& run : runs_) {
      PutU64(chunk.bytes, run.first_bit);
      PutU64(chunk.bytes, run.bytes.size());
      chunk.bytes.append(reinterpret_cast<const char*>(run.bytes.data()), run.bytes.size());
    }
    return true;
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const auto n = static_cast<std::size_t>(chunk.count);
    const bool indices_only = !chunk.bytes.empty() && chunk.bytes[0] == 1;
    // The runs, in place (each carries its padding).
    std::vector<E57BitView> runs;
    std::size_t at = 1;
    while (at < chunk.bytes.size()) {
      std::uint64_t first_bit, size;
      std::memcpy(&first_bit, chunk.bytes.data() + at, 8);
      std::memcpy(&size, chunk.bytes.data() + at + 8, 8);
      at += 16;
      runs.push_back({reinterpret_cast<const std::uint8_t*>(chunk.bytes.data() + at),
                      static_cast<unsigned>(first_bit)});
      at += static_cast<std::size_t>(size);
    }
    out.valid.resize(n);
    if (header_.lattice == Lattice::kIndexed) {
      out.grid_row.resize(n);
      out.grid_column.resize(n);
    }
    if (!indices_only) {
      out.xyz.resize(3 * n);
      out.intensity.resize(n);
      if (header_.has_colour) out.rgb.resize(3 * n);
      out.attributes.resize(header_.attributes.record_bytes() * n);
    }
    // Runs of an indices-only chunk: row, column, [invalid state].
    Block block{chunk, runs, indices_only};
    block.row_run = indices_only ? 0 : roles_[kRow];
    block.column_run = indices_only ? 1 : roles_[kColumn];
    block.state_run = indices_only ? (runs.size() > 2 ? 2 : -1) : roles_[kInvalidState];
    // Block by block, so the temporaries stay small whatever the chunk.
    for (std::size_t first = 0; first < n; first += kBlock)
      ASBUILT_RETURN_IF_ERROR(DecodeBlock(block, first, std::min(kBlock, n - first), out));
    return Status::Ok();
  }

 private:
  // Reads the prototype field `field_name` (when the scan has it) for `role`.
  Status Use(Role role, const char* field_name) {
    const int index = scan_.FieldIndex(field_name);
    if (index < 0) return Status::Ok();
    const E57Field& field = scan_.prototype[static_cast<std::size_t>(index)];
    if (field.type == E57FieldType::kString)
      return Status::BadInput(where_ + ": " + field_name + " is a String, not a number");
    const bool integral =
        field.type == E57FieldType::kInteger || field.type == E57FieldType::kScaledInteger;
    if ((role == kInvalidState || role == kIntensityInvalid || role == kColourInvalid ||
         role == kRow || role == kColumn) &&
        !integral)
      return Status::BadInput(where_ + ": " + field_name + " must be an Integer");
    roles_[role] = static_cast<int>(streams_.size());
    streams_.push_back(static_cast<std::size_t>(index));
    return Status::Ok();
  }

  // Every prototype field ingest does not read for a role (returnIndex, returnCount, timeStamp,
  // isTimeStampInvalid, extension fields ...) is an attribute of its name: an Integer as the
  // smallest integer type that holds its limits, a ScaledInteger as float64 (its scaled value),
  // Float as float32 and Double as float64; String fields are not kept (said so).
  void UseAttributes() {
    for (std::size_t index = 0; index < scan_.prototype.size(); ++index) {
      if (std::find(streams_.begin(), streams_.end(), index) != streams_.end()) continue;
      const E57Field& field = scan_.prototype[index];
      const std::string source = "E57 field '" + field.name + "'";
      std::optional<ChannelType> type;
      if (field.type == E57FieldType::kInteger) type = IntegerType(field);
      if (field.type == E57FieldType::kScaledInteger || field.type == E57FieldType::kDouble)
        type = ChannelType::kFloat64;
      if (field.type == E57FieldType::kFloat) type = ChannelType::kFloat32;
      if (!type) {
        header_.not_kept.push_back(source + ": a String");
      } else if (!header_.attributes.Add(field.name, *type, 1, source)) {
        header_.not_kept.push_back(source + ": a repeated name or too many fields");
      } else {
        attribute_streams_.push_back(static_cast<int>(streams_.size()));
        streams_.push_back(index);
      }
    }
  }

  static ChannelType IntegerType(const E57Field& f) {
    const std::int64_t lo = f.minimum, hi = f.maximum;
    if (lo >= 0 && hi <= 0xFF) return ChannelType::kUint8;
    if (lo >= -128 && hi <= 127) return ChannelType::kInt8;
    if (lo >= 0 && hi <= 0xFFFF) return ChannelType::kUint16;
    if (lo >= -32768 && hi <= 32767) return ChannelType::kInt16;
    if (lo >= 0 && hi <= 0xFFFFFFFFll) return ChannelType::kUint32;
    if (lo >= -2147483648ll && hi <= 2147483647ll) return ChannelType::kInt32;
    return ChannelType::kInt64;
  }

  // Cartesian coordinates, else spherical ones, and their invalid state.
  Status UseCoordinates() {
    const bool cartesian = scan_.FieldIndex("cartesianX") >= 0 &&
                           scan_.FieldIndex("cartesianY") >= 0 &&
                           scan_.FieldIndex("cartesianZ") >= 0;
    spherical_ = !cartesian && scan_.FieldIndex("sphericalRange") >= 0 &&
                 scan_.FieldIndex("sphericalAzimuth") >= 0 &&
                 scan_.FieldIndex("sphericalElevation") >= 0;
    if (!cartesian && !spherical_)
      return Status::BadInput(where_ +
                              ": the prototype has neither cartesianX/Y/Z nor "
                              "sphericalRange/Azimuth/Elevation");
    // Coordinates that are all constant integers take no bytes, so nothing in the file bounds
    // how many records such a scan claims.
    const char* coordinates[2][4] = {
        {"cartesianX", "cartesianY", "cartesianZ", "cartesianInvalidState"},
        {"sphericalRange", "sphericalAzimuth", "sphericalElevation", "sphericalInvalidState"}};
    const char* const* names = coordinates[spherical_ ? 1 : 0];
    bool constant = true;
    for (int k = 0; k < 3; ++k) {
      const E57Field& field = scan_.prototype[static_cast<std::size_t>(scan_.FieldIndex(names[k]))];
      constant = constant && field.bits == 0 && field.type != E57FieldType::kFloat &&
                 field.type != E57FieldType::kDouble;
    }
    if (constant && scan_.record_count > 0)
      return Status::BadInput(where_ +
                              ": all coordinates are constant integers (no data bounds "
                              "its record count of " +
                              std::to_string(scan_.record_count) + ")");
    ASBUILT_RETURN_IF_ERROR(Use(kX, names[0]));
    ASBUILT_RETURN_IF_ERROR(Use(kY, names[1]));
    ASBUILT_RETURN_IF_ERROR(Use(kZ, names[2]));
    return Use(kInvalidState, names[3]);
  }

  // rowIndex and columnIndex with a known grid (indexBounds, else the index fields' limits) make
  // the scan indexed.
  Status UseLattice() {
    const int row = scan_.FieldIndex("rowIndex"), column = scan_.FieldIndex("columnIndex");
    if (row < 0 || column < 0) return Status::Ok();
    const E57Field& r = scan_.prototype[static_cast<std::size_t>(row)];
    const E57Field& c = scan_.prototype[static_cast<std::size_t>(column)];
    E57IndexBounds bounds;
    if (scan_.index_bounds) {
      bounds = *scan_.index_bounds;
    } else {
      bounds.row_minimum = r.minimum;
      bounds.row_maximum = r.maximum;
      bounds.column_minimum = c.minimum;
      bounds.column_maximum = c.maximum;
    }
    const auto rows = static_cast<std::uint64_t>(bounds.row_maximum) -
                      static_cast<std::uint64_t>(bounds.row_minimum) + 1;
    const auto columns = static_cast<std::uint64_t>(bounds.column_maximum) -
                         static_cast<std::uint64_t>(bounds.column_minimum) + 1;
    // Index fields without bounds of their own (the 64-bit defaults) give no usable grid: such a
    // scan is treated as unstructured.
    if (!(rows > 0 && columns > 0 && rows <= (1u << 24) && columns <= (1u << 24)))
      return Status::Ok();
    // Every cell of the lattice costs ingest work (bands are built and emitted for it), but only
    // records cost bytes of the file: a lattice far larger than the records would let a tiny file
    // demand hours of empty bands. Scanners write a record per cell (no returns as invalid
    // records), so four cells per record plus a floor is generous.
    const std::uint64_t cells = rows * columns;
    if (cells > 4 * scan_.record_count + (std::uint64_t{1} << 20))
      return Status::BadInput(where_ + ": indexBounds declare a lattice of " +
                              std::to_string(columns) + " x " + std::to_string(rows) +
                              " cells for " + std::to_string(scan_.record_count) +
                              " records (more than 4 cells a record)");
    bounds_ = bounds;
    header_.lattice = Lattice::kIndexed;
    header_.width = static_cast<std::uint32_t>(columns);
    header_.height = static_cast<std::uint32_t>(rows);
    ASBUILT_RETURN_IF_ERROR(Use(kRow, "rowIndex"));
    return Use(kColumn, "columnIndex");
  }

  // How intensity and colour are normalised (their limits, else their fields').
  void SetLimits() {
    if (header_.has_intensity) {
      const E57Field& field =
          scan_.prototype[streams_[static_cast<std::size_t>(roles_[kIntensity])]];
      std::optional<std::pair<double, double>> range;
      if (scan_.intensity_limits)
        range.emplace(scan_.intensity_limits->minimum, scan_.intensity_limits->maximum);
      else if (field.type == E57FieldType::kInteger || field.type == E57FieldType::kScaledInteger)
        range = FieldRange(field);
      else if (field.float_minimum && field.float_maximum)
        range.emplace(*field.float_minimum, *field.float_maximum);
      if (range && range->second > range->first && std::isfinite(range->first) &&
          std::isfinite(range->second))
        intensity_ = Normaliser{range->first, range->second};
      else
        header_.intensity_is_float = true;
    }
    if (header_.has_colour) {
      for (int c = 0; c < 3; ++c) {
        const E57Field& field =
            scan_.prototype[streams_[static_cast<std::size_t>(roles_[kRed + c])]];
        std::pair<double, double> range{0, 255};
        if (scan_.colour_limits)
          range = {(*scan_.colour_limits)[static_cast<std::size_t>(c)].minimum,
                   (*scan_.colour_limits)[static_cast<std::size_t>(c)].maximum};
        else if (field.type == E57FieldType::kInteger || field.type == E57FieldType::kScaledInteger)
          range = FieldRange(field);
        if (!(range.second > range.first)) range = {0, 255};
        colour_[static_cast<std::size_t>(c)] = Normaliser{range.first, range.second};
      }
    }
  }

  // The readers of the scan's streams (and of its index streams alone), and the check that the
  // section bounds the record count.
  Status OpenStreams() {
    const std::string& name = file_->name();
    ASBUILT_ASSIGN_OR_RETURN(
        full_, E57VectorReader::Open(file_->pages(), scan_.points_offset, scan_.record_count,
                                     scan_.prototype, streams_, what_));
    if (header_.lattice == Lattice::kIndexed) {
      std::vector<std::size_t> index_streams = {
          streams_[static_cast<std::size_t>(roles_[kRow])],
          streams_[static_cast<std::size_t>(roles_[kColumn])]};
      if (roles_[kInvalidState] >= 0)
        index_streams.push_back(streams_[static_cast<std::size_t>(roles_[kInvalidState])]);
      ASBUILT_ASSIGN_OR_RETURN(
          indices_, E57VectorReader::Open(file_->pages(), scan_.points_offset, scan_.record_count,
                                          scan_.prototype, index_streams, what_));
    }
    for (std::size_t s : streams_)
      record_bits_ += scan_.prototype[s].bits;
    // Every record takes record_bits_ of the section (the coordinates take some, checked above),
    // so the section bounds the record count. Checked here, before any pass: the index-only pass
    // reads fields that may take no bits at all and would otherwise run through any count.
    const std::uint64_t section_bytes = full_->section_end() - full_->section_begin();
    if (record_bits_ > 0 && scan_.record_count > section_bytes * 8 / record_bits_ + 1)
      return Status::BadInput(name + ": byte " + std::to_string(full_->section_begin()) + ": " +
                              what_ + " declares " + std::to_string(scan_.record_count) +
                              " records of " + std::to_string(record_bits_) +
                              " bits, more than its compressed vector section of " +
                              std::to_string(section_bytes) + " bytes can hold");
    return Status::Ok();
  }

  static constexpr std::size_t kBlock = 1024;

  struct Block {
    const RawChunk& chunk;
    const std::vector<E57BitView>& runs;
    bool indices_only;
    int row_run = -1, column_run = -1, state_run = -1;
  };

  const E57Field& FieldOfRole(int role) const {
    return scan_.prototype[streams_[static_cast<std::size_t>(roles_[role])]];
  }

  Status Problem(const RawChunk& chunk, std::size_t record, const std::string& what) const {
    return Status::BadInput(file_->name() + ": byte " + std::to_string(chunk.first_offset) + ": " +
                            what_ + ": record " + std::to_string(chunk.first_index + record) + " " +
                            what);
  }

  // The attributes of records first .. first + count - 1 of the block.
  void DecodeAttributes(const Block& b, std::size_t first, std::size_t count,
                        PointBatch& out) const {
    const AttributeLayout& layout = header_.attributes;
    const std::size_t a = layout.record_bytes();
    std::int64_t raw[kBlock];
    double values[kBlock];
    for (std::size_t k = 0; k < attribute_streams_.size(); ++k) {
      const auto stream = static_cast<std::size_t>(attribute_streams_[k]);
      const E57Field& field = scan_.prototype[streams_[stream]];
      const AttributeField& to = layout.fields()[k];
      std::uint8_t* record = out.attributes.data() + a * first;
      if (field.type == E57FieldType::kInteger) {
        // Raw integers: exact beyond 2^53, written at the field's width.
        DecodeRawIntegers(field, b.runs[stream], first, count, raw);
        for (std::size_t i = 0; i < count; ++i, record += a)
          std::memcpy(record + to.offset, &raw[i], ChannelTypeBytes(to.type));
      } else {
        DecodeField(field, b.runs[stream], first, count, values);
        for (std::size_t i = 0; i < count; ++i, record += a)
          PutAttributeAs(record, to, values[i]);
      }
    }
  }

  Status DecodeBlock(const Block& b, std::size_t first, std::size_t count, PointBatch& out) const {
    std::int64_t raw[kBlock];
    std::fill_n(&out.valid[first], count, 1);
    if (b.state_run >= 0) {
      DecodeRawIntegers(FieldOfRole(kInvalidState), b.runs[static_cast<std::size_t>(b.state_run)],
                        first, count, raw);
      for (std::size_t i = 0; i < count; ++i)
        if (raw[i] != 0) out.valid[first + i] = 0;
    }
    if (header_.lattice == Lattice::kIndexed) {
      std::int64_t rows[kBlock];
      DecodeRawIntegers(FieldOfRole(kRow), b.runs[static_cast<std::size_t>(b.row_run)], first,
                        count, rows);
      DecodeRawIntegers(FieldOfRole(kColumn), b.runs[static_cast<std::size_t>(b.column_run)], first,
                        count, raw);
      for (std::size_t i = 0; i < count; ++i) {
        if (rows[i] < bounds_.row_minimum || rows[i] > bounds_.row_maximum ||
            raw[i] < bounds_.column_minimum || raw[i] > bounds_.column_maximum)
          return Problem(b.chunk, first + i,
                         "has row " + std::to_string(rows[i]) + ", column " +
                             std::to_string(raw[i]) + ", outside the index bounds rows " +
                             std::to_string(bounds_.row_minimum) + ".." +
                             std::to_string(bounds_.row_maximum) + ", columns " +
                             std::to_string(bounds_.column_minimum) + ".." +
                             std::to_string(bounds_.column_maximum));
        out.grid_row[first + i] = static_cast<std::uint32_t>(rows[i] - bounds_.row_minimum);
        out.grid_column[first + i] = static_cast<std::uint32_t>(raw[i] - bounds_.column_minimum);
      }
    }
    if (b.indices_only) return Status::Ok();
    auto run_of = [&](int role) { return b.runs[static_cast<std::size_t>(roles_[role])]; };
    double c[3][kBlock];
    for (int k = 0; k < 3; ++k)
      DecodeField(FieldOfRole(kX + k), run_of(kX + k), first, count, c[k]);
    for (std::size_t i = 0; i < count; ++i) {
      double x = c[0][i], y = c[1][i], z = c[2][i];
      const std::size_t p = first + i;
      if (!out.valid[p] || std::isnan(x) || std::isnan(y) || std::isnan(z)) {
        out.valid[p] = 0;
        x = y = z = 0;
      } else if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        return Problem(b.chunk, p, "has an infinite coordinate");
      } else if (spherical_) {
        const double r = x, azimuth = y, elevation = z;
        x = r * std::cos(elevation) * std::cos(azimuth);
        y = r * std::cos(elevation) * std::sin(azimuth);
        z = r * std::sin(elevation);
      }
      out.xyz[3 * p] = x;
      out.xyz[3 * p + 1] = y;
      out.xyz[3 * p + 2] = z;
    }
    if (!header_.has_intensity) {
      std::fill_n(&out.intensity[first], count, 0.5f);
    } else {
      double* v = c[0];
      DecodeField(FieldOfRole(kIntensity), run_of(kIntensity), first, count, v);
      const bool flags = roles_[kIntensityInvalid] >= 0;
      if (flags)
        DecodeRawIntegers(FieldOfRole(kIntensityInvalid), run_of(kIntensityInvalid), first, count,
                          raw);
      for (std::size_t i = 0; i < count; ++i) {
        if (!std::isfinite(v[i]) && out.valid[first + i])
          return Problem(b.chunk, first + i, "has a non-finite intensity");
        out.intensity[first + i] =
            flags && raw[i] != 0
                ? 0.0f
                : static_cast<float>(header_.intensity_is_float ? v[i] : intensity_(v[i]));
      }
    }
    if (header_.has_colour) {
      for (int k = 0; k < 3; ++k) {
        double* v = c[k];
        DecodeField(FieldOfRole(kRed + k), run_of(kRed + k), first, count, v);
        const Normaliser& scale = colour_[static_cast<std::size_t>(k)];
        for (std::size_t i = 0; i < count; ++i) {
          const double level = std::clamp(std::round(scale(v[i]) * 255.0), 0.0, 255.0);
          out.rgb[3 * (first + i) + static_cast<std::size_t>(k)] =
              std::isfinite(level) ? static_cast<std::uint8_t>(level) : 0;
        }
      }
      if (roles_[kColourInvalid] >= 0) {
        DecodeRawIntegers(FieldOfRole(kColourInvalid), run_of(kColourInvalid), first, count, raw);
        for (std::size_t i = 0; i < count; ++i)
          if (raw[i] != 0) std::fill_n(&out.rgb[3 * (first + i)], 3, 0);
      }
    }
    if (!attribute_streams_.empty()) DecodeAttributes(b, first, count, out);
    return Status::Ok();
  }

  std::shared_ptr<const E57File> file_;
  const E57Scan& scan_;
  std::string what_;
  std::array<int, kRoles> roles_{};
  std::vector<std::size_t> streams_;
  std::vector<int> attribute_streams_;  // positions in streams_ of the attributes, in order
  bool spherical_ = false, indices_only_ = false;
  std::string where_;  // "<file>: XML byte B: /data3D/i", for messages about the prototype
  E57IndexBounds bounds_;
  Normaliser intensity_;
  std::array<Normaliser, 3> colour_{};
  std::uint64_t record_bits_ = 0;
  std::unique_ptr<E57VectorReader> full_, indices_;
  std::vector<E57BitRun> runs_;
};

}  // namespace

Result<std::shared_ptr<const E57File>> E57File::Open(const std::string& path,
                                                     const std::string& name,
                                                     std::uint64_t max_xml_bytes) {
  std::shared_ptr<E57File> file(new E57File());
  ASBUILT_ASSIGN_OR_RETURN(file->pages_, E57PagedFile::Open(path, name));
  const E57FileHeader& header = file->pages_->header();
  if (header.xml_logical_length > max_xml_bytes)
    return Status::BadInput(
        name + ": byte 32: an XML section of " + std::to_string(header.xml_logical_length) +
        " bytes is more than the memory budget allows (" + std::to_string(max_xml_bytes) + ")");
  std::string xml(static_cast<std::size_t>(header.xml_logical_length), '\0');
  ASBUILT_RETURN_IF_ERROR(file->pages_->Read(
      E57PagedFile::ToLogical(header.xml_physical_offset),
      {reinterpret_cast<std::uint8_t*>(xml.data()), xml.size()}, "the XML section"));
  ASBUILT_ASSIGN_OR_RETURN(file->document_, ParseE57Xml(xml, name));
  for (const E57Image& image : file->document_.images) {
    if (image.encoding.empty()) continue;
    if (!E57PagedFile::IsPayload(image.blob_offset) ||
        E57PagedFile::ToLogical(image.blob_offset) > file->pages_->logical_size() ||
        file->pages_->logical_size() - E57PagedFile::ToLogical(image.blob_offset) < 16 ||
        image.blob_bytes >
            file->pages_->logical_size() - E57PagedFile::ToLogical(image.blob_offset) - 16)
      return Status::BadInput(name + ": byte " + std::to_string(image.blob_offset) + ": image '" +
                              image.name + "': its blob of " + std::to_string(image.blob_bytes) +
                              " bytes does not lie inside the file");
  }
  return std::shared_ptr<const E57File>(std::move(file));
}

Status E57File::ReadImage(const E57Image& image, std::size_t chunk_bytes,
                          const std::function<Status(std::span<const std::uint8_t>)>& each) const {
  const std::string where =
      name() + ": byte " + std::to_string(image.blob_offset) + ": image '" + image.name + "': ";
  // The blob section's header (ASTM E2807 §9.6): section id 0, 7 reserved bytes, the section's
  // logical length with the header.
  const std::uint64_t logical = E57PagedFile::ToLogical(image.blob_offset);
  std::uint8_t header[16];
  ASBUILT_RETURN_IF_ERROR(pages_->Read(logical, header, "a blob section header"));
  std::uint64_t section = 0;
  std::memcpy(&section, header + 8, sizeof section);
  if (header[0] != 0)
    return Status::BadInput(where + "its blob section has id " + std::to_string(header[0]) +
                            ", not 0 (a blob)");
  if (section < 16 || section - 16 < image.blob_bytes)
    return Status::BadInput(where + "its blob section of " + std::to_string(section) +
                            " bytes is shorter than the " + std::to_string(image.blob_bytes) +
                            " bytes of the image");
  std::vector<std::uint8_t> buffer;
  for (std::uint64_t done = 0; done < image.blob_bytes;) {
    buffer.resize(static_cast<std::size_t>(
        std::min<std::uint64_t>(std::max<std::size_t>(chunk_bytes, 1), image.blob_bytes - done)));
    ASBUILT_RETURN_IF_ERROR(pages_->Read(logical + 16 + done, buffer, "an image blob"));
    ASBUILT_RETURN_IF_ERROR(each(buffer));
    done += buffer.size();
  }
  return Status::Ok();
}

Result<std::unique_ptr<PointReader>> E57File::OpenScan(std::shared_ptr<const E57File> file,
                                                       std::size_t index) {
  auto reader = std::make_unique<E57ScanReader>(std::move(file), index);
  ASBUILT_RETURN_IF_ERROR(reader->Init());
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
