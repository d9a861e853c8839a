// `asbuilt export-image ARCHIVE NAME [--scan ID|NAME] -o OUT.jpg|.png|-`: an image a scan file
// carried (an E57 images2D photo, kept at ingest: storage/image_blob.hpp) written out as the file
// it is, byte for byte; the output's extension must say its type (.jpg/.jpeg for JPEG, .png for
// PNG) or it is refused.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>

#include "engine/formats/output_file.hpp"
#include "storage/archive_meta.hpp"
#include "storage/image_blob.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"

namespace asbuilt::cli {
namespace {

struct ExportImageOptions {
  std::string archive, name, scan, output;
};

struct Found {
  ScanInfo scan;
  std::size_t index = 0;  // in scan.images
};

// The images called `name` (of the scan `scan` names, when given).
Result<Found> FindImage(const std::vector<ScanInfo>& scans, const std::string& name,
                        const std::string& scan) {
  std::vector<ScanInfo> candidates = scans;
  if (!scan.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(ScanInfo only, FindScan(scans, scan));
    candidates = {only};
  }
  std::vector<Found> found;
  std::string listed;
  for (const ScanInfo& s : candidates)
    for (std::size_t k = 0; k < s.images.size(); ++k) {
      listed += (listed.empty() ? "" : ", ") +
                ("'" + s.images[k].name + "' (scan " + std::to_string(s.id) + " " + s.name + ")");
      if (s.images[k].name == name) found.push_back({s, k});
    }
  if (found.empty())
    return Status::NotFound("no image '" + name + "'" +
                            (scan.empty() ? std::string() : " in scan " + scan) + "; " +
                            (listed.empty() ? "the archive holds no images" : "images: " + listed));
  if (found.size() > 1) {
    std::string which;
    for (const Found& f : found)
      which += " " + std::to_string(f.scan.id);
    return Status::InvalidArgument("several scans hold an image '" + name + "' (scans" + which +
                                   "): give --scan");
  }
  return found.front();
}

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// The output's name must say what the bytes are (standard output takes either).
Status CheckExtension(const std::string& output, const SourceImage& image) {
  if (output == "-") return Status::Ok();
  const std::string name = Lower(output);
  const auto ends = [&](const char* suffix) { return name.ends_with(suffix); };
  const bool jpeg = ends(".jpg") || ends(".jpeg"), png = ends(".png");
  if ((image.encoding == "jpeg" && jpeg) || (image.encoding == "png" && png)) return Status::Ok();
  return Status::InvalidArgument(output + ": image '" + image.name + "' is " + image.encoding +
                                 ": name the output " +
                                 (image.encoding == "png" ? "*.png" : "*.jpg or *.jpeg"));
}

}  // namespace

void AddExportImageCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<ExportImageOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "export-image",
      "Write an image a scan file carried (an E57 images2D photo) as the JPEG or PNG file it is",
      [options, &invocation]() -> Status {
        // Through the federation: the scan may sit in a shard of a --cluster job.
        ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive archive,
                                 OpenFederatedReadOnly(options->archive));
        ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, archive.Scans());
        ASBUILT_ASSIGN_OR_RETURN(const Found found, FindImage(scans, options->name, options->scan));
        ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located holder,
                                 archive.FindScan(std::to_string(found.scan.id)));
        ASBUILT_ASSIGN_OR_RETURN(auto snapshot, holder.store->Snapshot());
        const SourceImage& image = found.scan.images[found.index];
        if (!image.stored)
          return Status::NotFound("image '" + image.name + "' of scan " +
                                  std::to_string(found.scan.id) +
                                  " was listed but not kept (no blob in its file, or ingested "
                                  "before images were kept: ingest the file again with --replace)");
        ASBUILT_RETURN_IF_ERROR(CheckExtension(options->output, image));
        ASBUILT_ASSIGN_OR_RETURN(auto out, OutputFile::Open(options->output));
        ASBUILT_RETURN_IF_ERROR(
            ForEachImageChunk(snapshot, found.scan.id, static_cast<std::uint16_t>(found.index),
                              image.bytes, [&](std::span<const std::uint8_t> bytes) {
                                return out->Write(bytes.data(), bytes.size());
                              }));
        ASBUILT_RETURN_IF_ERROR(out->Commit());
        if (!invocation.common.quiet && options->output != "-")
          std::printf("%s: image '%s' of scan %u %s, %s %llu x %llu, %llu bytes\n",
                      options->output.c_str(), image.name.c_str(), found.scan.id,
                      found.scan.name.c_str(), image.encoding.c_str(),
                      static_cast<unsigned long long>(image.width),
                      static_cast<unsigned long long>(image.height),
                      static_cast<unsigned long long>(image.bytes));
        return Status::Ok();
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("name", options->name, "The image's name (as info lists it)")->required();
  command->add_option("--scan", options->scan, "Scan id or name, when several hold the name");
  command->add_option("-o,--output", options->output, "Output file: *.jpg/*.jpeg or *.png, or -")
      ->required();
}

}  // namespace asbuilt::cli
