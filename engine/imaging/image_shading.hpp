// Image kinds of a scan and how a cell's values become pixel bytes.
//
// Owns: the kinds (reflectance, range, normals, confidence, colour, labels, distance), the
// channel each reads, the
// tone mapping of each and the robust-percentile stretch (a pass over the scan's tiles,
// histogram only, bounded memory), which is the default: min–max contrast is flat on real scans
// (a few specular or far returns set the ends), the 1st–99th percentiles are not. Pixel values,
// 8 bits:
// - reflectance (seed 000 §1, "normalizing the logarithms of the reflectance value between 0 and
//   255"): L = ln(max(q, 1)/65535) of the stored 16-bit intensity q, and
//     pixel = 1 + round(254 · clamp((L − L_lo) / (L_hi − L_lo), 0, 1)),
//   L_lo, L_hi the p_lo-th and p_hi-th percentiles of L over the cells' nearest points
//   (kDefaultStretch, or --percentile p_lo,p_hi; 0,100 gives min–max);
// - range: pixel = 1 + round(254 · clamp((r − r_lo) / (r_hi − r_lo), 0, 1)), r_lo, r_hi the
//   percentiles of r;
// - normals (layer `normals`, scanner frame): RGB, channel = 1 + round(127 · (n_k + 1)), 1..255;
// - confidence k_p of the `normals` layer (seed 001 eq. 4.2), stretched between its
//   percentiles as the others (k_p crowds near 1 on smooth surfaces: 0..1 is almost all white);
// - colour: the stored RGB, each channel at least 1;
// - labels (`detect`'s `labels` layer): one colour per primitive, LabelColour(id) — a stable
//   function of the id alone, so a primitive keeps its colour from image to image and run to
//   run — and kUnlabelledPixel grey for points no primitive took; nearest sampling only (a blend
//   of two ids is no id);
// - distance (the `distance` layer: K of seed 001 eq. 4.11 against a solid model, Fig 4.5a): a
//   diverging ramp over ±K_s, K_s the HI-th percentile of |K| over the scan (lo = −K_s, hi = K_s;
//   LO is not used): blue for K < 0 (inside the model: material lost), white at 0, red for K > 0
//   (outside: material added), each channel at least 1; a point that is no mesh vertex has no K
//   and shows as no return;
// - regions (`segment`'s `regions` layer, seed 001 §4.5): one colour per region id, as labels.
// A cell without a return (or without a normal) is 0 — grey 0, or RGB 0 0 0 — which no returned
// cell can be, so no-return cells stay recognisable in every image.
// Thread-safety: Shading is immutable; ComputeShading reads one snapshot.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "engine/imaging/cell_window.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

enum class ImageKind : std::uint8_t {
  kReflectance,
  kRange,
  kNormals,
  kConfidence,
  kColour,
  kLabels,
  kDistance,
  kRegions
};
// "reflectance" | "range" | "normals" | "confidence" | "colour" (or "color") | "labels" |
// "distance" | "regions";
// kInvalidArgument otherwise.
Result<ImageKind> ParseImageKind(std::string_view name);
std::string_view ImageKindName(ImageKind kind);
CellChannel ChannelOf(ImageKind kind);
// Bytes per pixel of the kind's images: 1 (grey) or 3 (RGB).
int PixelBytes(ImageKind kind);

inline constexpr std::uint8_t kNoReturnPixel = 0;
// Labels: the grey of a returned point that no primitive took.
inline constexpr std::uint8_t kUnlabelledPixel = 96;

// The colour of primitive `id` ≥ 1 in a labels image: hue from Knuth's multiplicative hash
// (id · 2654435761 mod 2^32, the golden-ratio sequence, so consecutive ids lie far apart on the
// hue circle), saturation 0.55..1 and value 0.7..1 from a second mix of the id, so no label is
// grey (unlabelled) or black (no return).
std::array<std::uint8_t, 3> LabelColour(std::uint32_t id);

struct Shading {
  ImageKind kind = ImageKind::kReflectance;
  double lo = 0, hi = 1;  // the value range stretched over 1..255 (reflectance: of ln I)

  // Writes PixelBytes(kind) bytes for the channel values `values`, or the no-return value for
  // nullptr.
  void Shade(const float* values, std::uint8_t* out) const;
};

// Percentiles in [0, 100], lo < hi, for the robust stretch.
struct Percentiles {
  double lo = 1, hi = 99;
};
inline constexpr Percentiles kDefaultStretch{1, 99};
// "LO,HI" → Percentiles; kInvalidArgument unless 0 ≤ LO < HI ≤ 100.
Result<Percentiles> ParsePercentiles(std::string_view text);

// The shading of `kind` for `scan`: reflectance, range and confidence stretched between the
// `percentiles` (kDefaultStretch when none) of a pass over the scan's tiles (its normals layer
// for confidence, its distance layer for distance: kNotFound without one); normals, colour and
// labels have a fixed scale
// (kInvalidArgument with percentiles). `threads` decode in parallel (0 = all cores).
// `sample_tiles` > 0 estimates the percentiles from at most that many tiles spread over the grid
// (a Fibonacci lattice, deterministic; every tile when the grid has no more): the pass then costs
// those tiles, not the scan — the browser studio's first image — and the percentiles are those
// of a sample (a few hundred tiles hold a million points or so: the 1st and 99th percentiles
// move by a bin or two). A sample without a value falls back to every tile.
Result<Shading> ComputeShading(const TileStore& store, const ScanInfo& scan, ImageKind kind,
                               std::optional<Percentiles> percentiles, unsigned threads,
                               std::uint32_t sample_tiles = 0);

}  // namespace asbuilt
