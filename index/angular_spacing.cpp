#include "index/angular_spacing.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <tuple>

namespace asbuilt {
namespace {

constexpr double kTurn = 2 * std::numbers::pi;

// Thresholds of the measurement, in rough steps or as fractions (see the header).
constexpr double kClusterGap = 0.25;     // neighbours farther apart start a new cluster
constexpr double kMaxJitter = 1.0 / 32;  // entries with more quantisation error are left out
constexpr double kMultipleSlack = 0.2;   // a gap within this of a multiple of the step is one
constexpr double kMaxMultiple = 8;       // longer gaps (empty columns) are not used
constexpr double kLatticeShare = 0.8;    // of the gaps that must be multiples
constexpr std::size_t kMinGaps = 64;

// The gaps between successive cluster centres of each strip of `entries` (sorted here), and the
// centres themselves.
void ClusterGaps(std::vector<SpacingSample::Entry> entries, double rough, std::vector<double>& gaps,
                 std::vector<double>& centres) {
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return a.strip != b.strip ? a.strip < b.strip : a.angle < b.angle;
  });
  const double split = kClusterGap * rough;
  std::size_t i = 0;
  while (i < entries.size()) {
    const std::uint32_t strip = entries[i].strip;
    double previous_centre = 0;
    bool have_previous = false;
    while (i < entries.size() && entries[i].strip == strip) {
      double sum = entries[i].angle;
      std::size_t n = 1;
      while (i + n < entries.size() && entries[i + n].strip == strip &&
             entries[i + n].angle - entries[i + n - 1].angle <= split) {
        sum += entries[i + n].angle;
        ++n;
      }
      const double centre = sum / static_cast<double>(n);
      if (have_previous) gaps.push_back(centre - previous_centre);
      centres.push_back(centre);
      previous_centre = centre;
      have_previous = true;
      i += n;
    }
  }
}

std::optional<AxisSpacing> MeasureAxis(const std::vector<SpacingSample::Entry>& all, double rough,
                                       std::vector<double>& centres) {
  std::vector<SpacingSample::Entry> entries;
  entries.reserve(all.size());
  for (const auto& e : all)
    if (e.jitter <= kMaxJitter * rough) entries.push_back(e);
  std::vector<double> gaps;
  ClusterGaps(std::move(entries), rough, gaps, centres);
  if (gaps.size() < kMinGaps) return std::nullopt;
  std::vector<double> sorted = gaps;
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  const double median = *middle;
  if (!(median > 0)) return std::nullopt;
  double sum = 0, multiples = 0;
  std::size_t used = 0, considered = 0;
  for (const double g : gaps) {
    const double k = std::round(g / median);
    if (k > kMaxMultiple) continue;
    ++considered;
    if (k < 1 || std::abs(g / median - k) > kMultipleSlack) continue;
    sum += g;
    multiples += k;
    ++used;
  }
  if (used < kMinGaps ||
      static_cast<double>(used) < kLatticeShare * static_cast<double>(considered))
    return std::nullopt;
  AxisSpacing axis = PhaseAt(centres, sum / multiples);
  axis.gaps = used;
  return axis;
}

std::uint32_t Mix(std::uint32_t x) {  // the murmur3 finaliser
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

}  // namespace

int SpacingSample::StripLevel(std::uint32_t strip) {
  // A table of every strip's level (400 KB, built once): a load instead of a hash per point.
  static const std::vector<std::uint8_t> levels = [] {
    std::vector<std::uint8_t> table(kStrips);
    for (std::uint32_t s = 0; s < kStrips; ++s)
      table[s] = static_cast<std::uint8_t>(std::countr_zero(Mix(s + 1) | 0x80000000u));
    return table;
  }();
  return levels[strip];
}

void SpacingSample::Strips::Add(const Entry& entry) {
  entries.push_back(entry);
  if (entries.size() > kCap) Raise(level + 1);
}

void SpacingSample::Strips::Raise(int to) {
  level = std::max(level, to);
  for (;;) {
    std::erase_if(entries, [&](const Entry& e) { return StripLevel(e.strip) < level; });
    if (entries.size() <= kCap || level >= 31) return;
    ++level;
  }
}

void SpacingSample::Strips::Merge(const Strips& other) {
  const int to = std::max(level, other.level);
  for (const Entry& e : other.entries)
    if (StripLevel(e.strip) >= to) entries.push_back(e);
  Raise(to);
}

void SpacingSample::Merge(const SpacingSample& other) {
  rows_.Merge(other.rows_);
  columns_.Merge(other.columns_);
}

namespace {

double RepeatedShareOf(std::vector<SpacingSample::Entry> entries) {
  using Entry = SpacingSample::Entry;
  const auto key = [](const Entry& e) { return std::tie(e.strip, e.angle, e.jitter); };
  std::sort(entries.begin(), entries.end(),
            [&](const Entry& a, const Entry& b) { return key(a) < key(b); });
  std::size_t repeats = 0;
  for (std::size_t i = 1; i < entries.size(); ++i)
    repeats += key(entries[i]) == key(entries[i - 1]);
  return entries.empty() ? 0.0 : static_cast<double>(repeats) / static_cast<double>(entries.size());
}

}  // namespace

double SpacingSample::RepeatedShare() const {
  constexpr std::size_t kFewest = 256;
  if (rows_.entries.size() < kFewest || columns_.entries.size() < kFewest) return 0;
  // An exporter that repeats points repeats many (every point, or whole frames); a few exact
  // coincidences are chance, and counting them would make the grid depend on how the angles'
  // jitter was computed.
  constexpr double kSmallestRepeatedShare = 0.05;
  const double share = std::min(RepeatedShareOf(rows_.entries), RepeatedShareOf(columns_.entries));
  return share < kSmallestRepeatedShare ? 0.0 : share;
}

AxisSpacing PhaseAt(const std::vector<double>& angles, double step) {
  double s = 0, c = 0;
  for (const double a : angles) {
    const double turn = std::fmod(a / step, 1.0) * kTurn;
    s += std::sin(turn);
    c += std::cos(turn);
  }
  AxisSpacing axis;
  axis.step = step;
  if (angles.empty()) return axis;
  double phase = std::atan2(s, c) / kTurn * step;
  if (phase < 0) phase += step;
  axis.phase = phase >= step ? 0.0 : phase;
  axis.coherence = std::hypot(s, c) / static_cast<double>(angles.size());
  return axis;
}

AxisMeasurements MeasureEachAxis(const SpacingSample& sample, double rough_step) {
  AxisMeasurements out;
  if (!(rough_step > 0)) return out;
  std::vector<double> zenith_centres;
  out.azimuth = MeasureAxis(sample.row_entries(), rough_step, out.azimuth_centres);
  if (!out.azimuth) out.azimuth_centres.clear();
  out.zenith = MeasureAxis(sample.column_entries(), rough_step, zenith_centres);
  return out;
}

std::optional<MeasuredSpacing> MeasureSpacing(const SpacingSample& sample, double rough_step) {
  AxisMeasurements axes = MeasureEachAxis(sample, rough_step);
  if (!axes.azimuth || !axes.zenith) return std::nullopt;
  MeasuredSpacing out;
  out.azimuth = *axes.azimuth;
  out.zenith = *axes.zenith;
  out.azimuth_centres = std::move(axes.azimuth_centres);
  return out;
}

}  // namespace asbuilt
