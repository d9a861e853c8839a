// Declared parameters: defaults fill what is not given, every kind of bad value is refused with
// the parameter and what it accepts named, lists and optional parameters read back typed, and
// the visitor registry builds visitors from validated values only.
#include "engine/jobs/parameters.hpp"

#include <gtest/gtest.h>

#include "engine/visit/visitor_registry.hpp"

namespace asbuilt {
namespace {

constexpr ParameterSpec kSpecs[] = {
    {.name = "window",
     .type = ParameterType::kInteger,
     .default_text = "7",
     .help = "window",
     .min = 3,
     .max = 65},
    {.name = "sigma",
     .type = ParameterType::kNumber,
     .default_text = "0.5",
     .help = "sigma",
     .min = 0,
     .max = 1},
    {.name = "estimator",
     .type = ParameterType::kChoice,
     .default_text = "tukey",
     .help = "estimator",
     .choices = "tukey|lorentz|ls"},
    {.name = "keep", .type = ParameterType::kFlag, .default_text = "false", .help = "keep"},
    {.name = "rect",
     .type = ParameterType::kInteger,
     .help = "u0,v0,u1,v1",
     .min = 0,
     .max = 100,
     .count = 4},
    {.name = "pixel",
     .type = ParameterType::kNumber,
     .help = "U,V",
     .min = -10,
     .max = 10,
     .count = 2},
};

// The message of parsing `texts`, which must fail.
std::string Refusal(const ParameterTexts& texts) {
  const auto parsed = ParseParameters(kSpecs, texts);
  EXPECT_FALSE(parsed.ok());
  if (parsed.ok()) return "";
  EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
  return parsed.status().message();
}

TEST(Parameters, DefaultsFillWhatIsNotGiven) {
  const auto values = ParseParameters(kSpecs, {{"window", "9"}, {"keep", "true"}});
  ASSERT_TRUE(values.ok()) << values.status().ToString();
  EXPECT_EQ(values->Integer("window"), 9);
  EXPECT_TRUE(values->Given("window"));
  EXPECT_DOUBLE_EQ(values->Number("sigma"), 0.5);
  EXPECT_FALSE(values->Given("sigma"));
  EXPECT_EQ(values->Choice("estimator"), "tukey");
  EXPECT_TRUE(values->Flag("keep"));
  EXPECT_FALSE(values->Given("rect"));
  EXPECT_TRUE(values->Integers("rect").empty());
  EXPECT_FALSE(ParseParameters(kSpecs, {{"keep", "0"}})->Flag("keep"));
  EXPECT_TRUE(ParseParameters(kSpecs, {{"keep", "1"}})->Flag("keep"));
}

TEST(Parameters, BadValuesNameTheParameterAndWhatItAccepts) {
  EXPECT_EQ(Refusal({{"window", "99"}}), "parameter window: '99' is not an integer in [3, 65]");
  EXPECT_EQ(Refusal({{"window", "7.5"}}), "parameter window: '7.5' is not an integer in [3, 65]");
  EXPECT_EQ(Refusal({{"sigma", "nan"}}), "parameter sigma: 'nan' is not a number in [0, 1]");
  EXPECT_EQ(Refusal({{"sigma", ""}}), "parameter sigma: '' is not a number in [0, 1]");
  EXPECT_EQ(Refusal({{"estimator", "median"}}),
            "parameter estimator: 'median' is not one of tukey, lorentz, ls");
  EXPECT_EQ(Refusal({{"keep", "yes"}}), "parameter keep: 'yes' is not true or false");
  EXPECT_EQ(Refusal({{"rect", "1,2,3"}}),
            "parameter rect: '1,2,3' is not 4 integers in [0, 100], separated by commas");
  EXPECT_NE(Refusal({{"rect", "1,2,3,4,5"}}).find("4 integers"), std::string::npos);
  EXPECT_NE(Refusal({{"rect", "1,2,3,101"}}).find("[0, 100]"), std::string::npos);
  EXPECT_EQ(Refusal({{"colour", "red"}}),
            "unknown parameter 'colour' (known: window, sigma, estimator, keep, rect, pixel)");
}

TEST(Parameters, ListsReadBackTyped) {
  const auto values = ParseParameters(kSpecs, {{"rect", "1,2,30,40"}, {"pixel", "-1.5,2e-1"}});
  ASSERT_TRUE(values.ok()) << values.status().ToString();
  EXPECT_EQ(values->Integers("rect"), (std::vector<long>{1, 2, 30, 40}));
  EXPECT_EQ(values->Numbers("pixel"), (std::vector<double>{-1.5, 0.2}));
  EXPECT_TRUE(values->Given("pixel"));
}

TEST(Parameters, DescriptionsSayWhatIsAccepted) {
  EXPECT_EQ(DescribeAccepted(kSpecs[0]), "an integer in [3, 65]");
  EXPECT_EQ(DescribeAccepted(kSpecs[1]), "a number in [0, 1]");
  EXPECT_EQ(DescribeAccepted(kSpecs[2]), "one of tukey, lorentz, ls");
  EXPECT_EQ(DescribeAccepted(kSpecs[5]), "2 numbers in [-10, 10], separated by commas");
  EXPECT_EQ(ChoiceNames(kSpecs[2]), (std::vector<std::string_view>{"tukey", "lorentz", "ls"}));
  EXPECT_TRUE(CheckParameterText(kSpecs[2], "ls").ok());
  EXPECT_FALSE(CheckParameterText(kSpecs[2], "l").ok());
}

// A visitor whose factory records what it was given.
class Probe final : public Visitor {
 public:
  explicit Probe(long window) : window_(window) {}
  std::string name() const override { return "probe"; }
  std::string parameters() const override { return "window=" + std::to_string(window_); }
  std::string output() const override { return "probe"; }
  int halo() const override { return 0; }
  Status Visit(TileContext&) const override { return Status::Ok(); }

 private:
  long window_;
};

Result<std::unique_ptr<Visitor>> MakeProbe(const ParameterValues& values) {
  if (values.Integer("window") % 2 == 0)
    return Status::InvalidArgument("parameter window: must be odd");
  return std::unique_ptr<Visitor>(new Probe(values.Integer("window")));
}

constexpr VisitorEntry kTable[] = {{"probe", "test", std::span(kSpecs).first(1), MakeProbe}};

TEST(VisitorRegistry, VisitorsAreBuiltFromValidatedValuesAndLookupNamesTheTable) {
  auto made = MakeVisitor(kTable, "probe", {});
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ((*made)->parameters(), "window=7");  // the declared default
  EXPECT_EQ((*MakeVisitor(kTable, "probe", {{"window", "9"}}))->parameters(), "window=9");
  const auto out_of_range = MakeVisitor(kTable, "probe", {{"window", "99"}});
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_EQ(out_of_range.status().message(),
            "visitor probe: parameter window: '99' is not an integer in [3, 65]");
  const auto even = MakeVisitor(kTable, "probe", {{"window", "8"}});
  ASSERT_FALSE(even.ok());
  EXPECT_EQ(even.status().message(), "visitor probe: parameter window: must be odd");
  EXPECT_FALSE(MakeVisitor(kTable, "probe", {{"sigma", "0.1"}}).ok());  // not probe's
  const auto missing = FindVisitor(kTable, "nope");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("probe"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
