#include "engine/ingest/formats/ptx_reader.hpp"

#include <algorithm>

namespace asbuilt {
namespace {

class PtxScanReader final : public PointReader {
 public:
  PtxScanReader(TextSource& source, const PtxHeader& scan, std::uint32_t band_columns,
                std::uint32_t next_column, std::optional<bool> has_colour)
      : source_(source), scan_(scan), band_columns_(band_columns), column_(next_column) {
    header_.points = std::uint64_t{scan.columns} * scan.rows;
    header_.lattice = Lattice::kColumnMajor;
    header_.invalid_reason = "no return";
    header_.width = scan.columns;
    header_.height = scan.rows;
    header_.line = scan.line;
    header_.has_intensity = true;  // 0..1 (0.5 where a line has none); clamped by the ingest
    header_.has_colour = has_colour.value_or(false);
    header_.colour_from_first_batch = !has_colour.has_value();
    header_.viewpoint = scan.pose;
    header_.sensor_frame = true;
    lines_left_ = std::uint64_t{scan.columns - next_column} * scan.rows;
    StartBand();
  }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    if (lines_left_ == 0) return false;
    chunk.first_index = header_.points - lines_left_;
    chunk.first_line = source_.line_number();
    chunk.first_offset = source_.offset();
    ASBUILT_ASSIGN_OR_RETURN(chunk.count,
                             source_.TakeLines(lines_left_in_band_, max_bytes, chunk.bytes));
    if (chunk.count == 0)
      return Status::BadInput(source_.path() + ": line " + std::to_string(source_.line_number()) +
                              ": file ends after " + std::to_string(header_.points - lines_left_) +
                              " of the " + std::to_string(header_.points) +
                              " points that the PTX header at line " + std::to_string(scan_.line) +
                              " declares");
    chunk.end_offset = source_.offset();
    chunk.end_line = source_.line_number() - 1;
    lines_left_ -= chunk.count;
    lines_left_in_band_ -= chunk.count;
    if (lines_left_in_band_ == 0 && lines_left_ > 0) {
      column_ += band_columns_;
      StartBand();
    }
    return true;
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    return ParsePtxPoints(chunk.bytes, chunk.first_line, source_.path(), out,
                          static_cast<std::size_t>(chunk.count));
  }

  Status Rewind() override {
    return Status::Unsupported(source_.path() + ": a PTX scan is read in one pass");
  }
  // The file's bytes (one reporter for all its scans); this scan's progress counts from where
  // its reader started.
  std::uint64_t data_bytes() const override { return source_.size_bytes(); }
  std::uint64_t data_offset() const override { return start_offset_; }

 private:
  void StartBand() {
    const std::uint32_t width = std::min(band_columns_, scan_.columns - column_);
    lines_left_in_band_ = std::uint64_t{width} * scan_.rows;
  }

  TextSource& source_;
  PtxHeader scan_;
  std::uint32_t band_columns_;
  std::uint32_t column_;  // first column of the band being read
  std::uint64_t lines_left_ = 0, lines_left_in_band_ = 0;
  std::uint64_t start_offset_ = source_.offset();
};

}  // namespace

Result<std::unique_ptr<PointReader>> PtxFile::NextScan() {
  ASBUILT_ASSIGN_OR_RETURN(const bool at_end, source_.AtEndIgnoringBlankLines());
  if (at_end) return std::unique_ptr<PointReader>();
  ASBUILT_RETURN_IF_ERROR(ReadPtxHeader(source_, header_));
  return std::unique_ptr<PointReader>(
      std::make_unique<PtxScanReader>(source_, header_, band_columns_, 0, std::nullopt));
}

std::unique_ptr<PointReader> PtxFile::ResumeScan(const PtxHeader& header, std::uint32_t next_column,
                                                 bool has_colour) {
  header_ = header;
  return std::make_unique<PtxScanReader>(source_, header_, band_columns_, next_column, has_colour);
}

}  // namespace asbuilt
