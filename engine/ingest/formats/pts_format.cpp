#include "engine/ingest/formats/pts_format.hpp"

#include <cmath>
#include <vector>

#include "engine/ingest/formats/record_chunker.hpp"
#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

// Leica's intensity range (-2048..2047) onto 0..1.
constexpr double kIntensityLow = -2048, kIntensitySpan = 4095;
// Blocks whose count disagrees that the notes name one by one; the rest are counted.
constexpr std::size_t kNamedMismatches = 5;

class PtsReader final : public PointReader {
 public:
  PtsReader(RecordChunker chunker, std::string name, int fields, std::uint64_t first_count,
            std::uint64_t first_count_line)
      : chunker_(std::move(chunker)),
        name_(std::move(name)),
        fields_(fields),
        first_count_(first_count),
        first_count_line_(first_count_line) {
    header_.has_intensity = fields == 4 || fields == 7;
    header_.intensity_is_float = false;
    header_.has_colour = fields >= 6;
    if (header_.has_intensity)
      header_.attributes.Add("pts_intensity", ChannelType::kFloat32, 1, "PTS intensity as written");
    StartPass();
  }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    ASBUILT_ASSIGN_OR_RETURN(const bool more, chunker_.Next(chunk, max_bytes));
    if (!more) {
      CloseBlock();
      notes_ = pass_notes_;
      mismatches_ = pass_mismatches_;
      return false;
    }
    // The count check, in file order: the parallel stage only skips count lines.
    (void)ForEachLine(chunk.bytes, chunk.first_line,
                      [&](std::string_view line, std::uint64_t number) {
                        std::uint64_t count = 0;
                        if (IsPtsCountLine(line, &count)) {
                          CloseBlock();
                          block_count_ = count;
                          block_line_ = number;
                        } else if (!IsBlankOrComment(line)) {
                          ++block_records_;
                        }
                        return Status::Ok();
                      });
    return true;
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const std::size_t estimate = chunk.bytes.size() / 32 + 1;
    out.xyz.reserve(3 * estimate);
    out.intensity.reserve(estimate);
    out.valid.reserve(estimate);
    const std::uint32_t record = header_.attributes.record_bytes();
    std::vector<std::string_view> fields;
    const bool intensity = header_.has_intensity;
    const int colour_at = intensity ? 4 : 3;
    const int wanted[7] = {0, 1, 2, intensity ? 3 : -1, -1, -1, -1};
    return ForEachLine(
        chunk.bytes, chunk.first_line, [&](std::string_view line, std::uint64_t line_number) {
          if (IsBlankOrComment(line) || IsPtsCountLine(line)) return Status::Ok();
          SplitFields(line, 0, fields);
          if (static_cast<int>(fields.size()) != fields_)
            return LineError(name_, line_number,
                             "has " + std::to_string(fields.size()) +
                                 " fields, the first point line " + std::to_string(fields_) +
                                 " (x y z intensity [r g b])");
          double v[7] = {};
          std::string problem;
          if (!ParseFiniteFields(fields, wanted, 4, v, problem))
            return LineError(name_, line_number, problem);
          out.xyz.insert(out.xyz.end(), {v[0], v[1], v[2]});
          if (intensity) {
            out.intensity.push_back(static_cast<float>((v[3] - kIntensityLow) / kIntensitySpan));
            const std::size_t at = out.attributes.size();
            out.attributes.resize(at + record);
            PutAttribute(&out.attributes[at], static_cast<float>(v[3]));
          } else {
            out.intensity.push_back(0.5f);
          }
          if (header_.has_colour) {
            for (int c = 0; c < 3; ++c) {
              double value = 0;
              const std::string_view field = fields[static_cast<std::size_t>(colour_at + c)];
              if (!ParseNumber(field, value) || value < 0 || value > 255 ||
                  value != std::floor(value))
                return LineError(
                    name_, line_number,
                    "colour component " + ShownText(field) + " is not an integer 0..255");
              out.rgb.push_back(static_cast<std::uint8_t>(value));
            }
          }
          out.valid.push_back(1);
          return Status::Ok();
        });
  }

  Status Rewind() override {
    StartPass();
    return chunker_.Rewind();
  }
  std::uint64_t data_bytes() const override { return chunker_.data_bytes(); }
  std::uint64_t data_offset() const override { return chunker_.data_offset(); }

  std::vector<std::string> notes() const override {
    std::vector<std::string> notes = notes_;
    if (mismatches_ > kNamedMismatches)
      notes.push_back(name_ + ": " + std::to_string(mismatches_ - kNamedMismatches) +
                      " more PTS blocks whose count line disagrees with their points");
    return notes;
  }

 private:
  // The first block's count line lies before the chunker's body.
  void StartPass() {
    block_count_ = first_count_;
    block_line_ = first_count_line_;
    block_records_ = 0;
    pass_notes_.clear();
    pass_mismatches_ = 0;
  }

  void CloseBlock() {
    if (block_records_ != block_count_) {
      if (++pass_mismatches_ <= kNamedMismatches)
        pass_notes_.push_back(name_ + ": line " + std::to_string(block_line_) +
                              ": the PTS count line declares " + std::to_string(block_count_) +
                              " points, " + std::to_string(block_records_) +
                              " follow it (all read)");
    }
    block_records_ = 0;
  }

  RecordChunker chunker_;  // used by the serial stage only
  std::string name_;
  int fields_;
  std::uint64_t first_count_, first_count_line_;
  // The serial stage's walk over the blocks of the pass in progress.
  std::uint64_t block_count_ = 0, block_line_ = 0, block_records_ = 0, pass_mismatches_ = 0;
  std::vector<std::string> pass_notes_;
  // Those of the last pass that ended.
  std::vector<std::string> notes_;
  std::uint64_t mismatches_ = 0;
};

}  // namespace

bool IsPtsCountLine(std::string_view line, std::uint64_t* count) {
  std::size_t i = 0, end = line.size();
  while (i < end && (line[i] == ' ' || line[i] == '\t'))
    ++i;
  while (end > i && (line[end - 1] == ' ' || line[end - 1] == '\t' || line[end - 1] == '\r'))
    --end;
  if (i == end || end - i > 19) return false;
  std::uint64_t value = 0;
  for (; i < end; ++i) {
    if (line[i] < '0' || line[i] > '9') return false;
    value = 10 * value + static_cast<std::uint64_t>(line[i] - '0');
  }
  if (count) *count = value;
  return true;
}

Result<std::unique_ptr<PointReader>> OpenPtsReader(const std::string& path,
                                                   const std::string& name) {
  ASBUILT_ASSIGN_OR_RETURN(TextSource source, TextSource::Open(path));
  std::string_view line;
  Status status;
  // The first count line, then the first point line (its field count is the file's).
  std::uint64_t count = 0, count_line = 0;
  std::uint64_t body_offset = 0, body_lines = 0;
  bool have_count = false;
  while (true) {
    const std::uint64_t number = source.line_number();
    if (!have_count) {
      body_offset = source.offset();
      body_lines = number - 1;
    }
    if (!source.NextLine(line, &status)) {
      ASBUILT_RETURN_IF_ERROR(status);
      return Status::BadInput(name + ": holds no points");
    }
    if (IsBlankOrComment(line)) continue;
    if (!have_count) {
      if (!IsPtsCountLine(line, &count))
        return LineError(
            name, number,
            "a PTS file starts with a line of its point count, not " + ShownText(line));
      have_count = true;
      count_line = number;
      body_offset = source.offset();
      body_lines = number;
      continue;
    }
    if (IsPtsCountLine(line)) continue;  // an empty block
    std::vector<std::string_view> fields;
    SplitFields(line, 0, fields);
    const int n = static_cast<int>(fields.size());
    if (n != 3 && n != 4 && n != 6 && n != 7)
      return LineError(name, number,
                       "a PTS point line has x y z intensity [r g b] (4 or 7 numbers; 3 or 6 "
                       "without intensity), this one " +
                           std::to_string(n) + " fields");
    RecordChunker::Body body;
    body.name = name;
    body.offset = body_offset;
    body.lines = body_lines;
    body.count = RecordChunker::kToEnd;
    ASBUILT_ASSIGN_OR_RETURN(RecordChunker chunker,
                             RecordChunker::OfText(std::move(source), std::move(body)));
    return std::unique_ptr<PointReader>(
        std::make_unique<PtsReader>(std::move(chunker), name, n, count, count_line));
  }
}

}  // namespace asbuilt
