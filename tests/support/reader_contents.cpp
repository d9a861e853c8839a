#include "tests/support/reader_contents.hpp"

#include "engine/ingest/pipeline/reader_pass.hpp"

namespace asbuilt::testing {

ReaderContents ReadEveryRecord(Result<std::unique_ptr<PointReader>> reader, std::size_t chunk_bytes,
                               int passes) {
  ReaderContents read;
  if (!reader.ok()) {
    read.status = reader.status();
    return read;
  }
  read.header = (*reader)->header();
  PassOptions pass;
  pass.chunk_bytes = chunk_bytes;
  for (int pass_number = 0; pass_number < passes && read.status.ok(); ++pass_number) {
    read.all = PointBatch{};
    if (pass_number > 0) {
      read.status = (*reader)->Rewind();
      if (!read.status.ok()) break;
    }
    read.status = ForEachBatch(**reader, pass, nullptr, [&](PointBatch& b) {
      read.all.xyz.insert(read.all.xyz.end(), b.xyz.begin(), b.xyz.end());
      read.all.intensity.insert(read.all.intensity.end(), b.intensity.begin(), b.intensity.end());
      read.all.rgb.insert(read.all.rgb.end(), b.rgb.begin(), b.rgb.end());
      read.all.valid.insert(read.all.valid.end(), b.valid.begin(), b.valid.end());
      read.all.attributes.insert(read.all.attributes.end(), b.attributes.begin(),
                                 b.attributes.end());
      return Status::Ok();
    });
  }
  read.notes = (*reader)->notes();
  return read;
}

}  // namespace asbuilt::testing
