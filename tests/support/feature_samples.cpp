#include "tests/support/feature_samples.hpp"

#include <cmath>
#include <numbers>

namespace asbuilt::testing {

std::vector<Feature> SampleFeatures() {
  const double c30 = std::cos(std::numbers::pi / 6), s30 = std::sin(std::numbers::pi / 6);
  std::vector<Feature> f(11);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i].id = i + 1;
    f[i].sources = {{0, static_cast<std::uint32_t>(i + 3), 1000 + i}};
  }
  f[0].name = "line 3 pipe 1";
  f[0].geometry = PipeFeature{{0, 0, 1}, {4, 0, 1}, 0.219075, 0.00818};
  f[0].standard = {"ASME B36.10M", "NPS 8", "STD"};
  f[0].connections = {{1, 2, 0}};
  f[1].name = "line 3 elbow 1";
  f[1].geometry =
      ElbowFeature{{4, 0.3048, 1}, {0, 0, 1}, {0, -1, 0}, 0.3048, std::numbers::pi / 2, 0.219075};
  f[1].standard = {"ASME B16.9", "NPS 8 LR 90", "STD"};
  f[1].connections = {{0, 1, 1}};
  f[2].geometry = TeeFeature{{0, 2, 1}, {1, 2, 1}, {0.5, 2, 1}, {0.5, 2.5, 1}, 0.2, 0.1};
  f[3].geometry = ReducerFeature{{0, 3, 1}, {0.3, 3, 1}, 0.2, 0.15, {0, 0, 1}, 0.025};
  f[4].geometry = CapFeature{{0, 4, 1}, {-1, 0, 0}, 0.2, 0.05};
  f[5].geometry =
      FlangeFeature{{0, 5, 1}, {1, 0, 0}, FlangeKind::kWeldNeck, 0.38, 0.03, 0.2, 0.25, 0.1};
  f[5].standard = {"ASME B16.5", "NPS 8 class 150", ""};
  f[6].geometry =
      SteelFeature{{0, 6, 0}, {0, 6, 3}, {1, 0, 0}, SectionKind::kChannel, 0.3, 0.09, 0.009, 0.013};
  f[6].standard = {"JIS G 3192", "[ 300x90x9x13", ""};
  f[7].geometry = BallFeature{{2, 9, 1}, 0.4};
  f[8].geometry = PrismFeature{
      {0, 8, 0}, {0, 0, 1}, {1, 0, 0}, {{0, 0}, {2, 0}, {2, 1}, {1, 1.5}, {0, 1}}, 0.2};
  f[9].geometry = BoxFeature{{2, 9, 1}, {c30, s30, 0}, {-s30, c30, 0}, {1, 2, 3}};
  f[10].name = "box minus ball";
  f[10].geometry = BooleanFeature{BooleanOp::kDifference, {10, 8}};
  f[7].consumed_by = 11;
  f[9].consumed_by = 11;
  return f;
}

}  // namespace asbuilt::testing
