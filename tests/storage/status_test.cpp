#include "storage/status.hpp"

#include <gtest/gtest.h>

namespace asbuilt {
namespace {

Result<int> Half(int value) {
  if (value % 2 != 0) return Status::InvalidArgument(std::to_string(value) + " is odd");
  return value / 2;
}

Result<int> Quarter(int value) {
  ASBUILT_ASSIGN_OR_RETURN(const int half, Half(value));
  ASBUILT_ASSIGN_OR_RETURN(const int quarter, Half(half));
  return quarter;
}

Status CheckPositive(int value) {
  if (value <= 0) return Status::BadInput("not positive");
  return Status::Ok();
}

Status CheckBoth(int a, int b) {
  ASBUILT_RETURN_IF_ERROR(CheckPositive(a));
  ASBUILT_RETURN_IF_ERROR(CheckPositive(b).WithContext("second"));
  return Status::Ok();
}

TEST(Status, DefaultIsOk) {
  Status status;
  EXPECT_TRUE(status.ok());
  EXPECT_EQ(status.ToString(), "ok");
}

TEST(Status, ToStringNamesCodeAndMessage) {
  EXPECT_EQ(Status::Corruption("tile 3: checksum").ToString(), "corruption: tile 3: checksum");
  EXPECT_EQ(Status::BadInput("x").code(), StatusCode::kBadInput);
}

TEST(Status, WithContextPrefixesFailuresOnly) {
  EXPECT_EQ(Status::BadInput("line 3: bad").WithContext("a.ptx").message(), "a.ptx: line 3: bad");
  EXPECT_TRUE(Status::Ok().WithContext("a.ptx").ok());
}

TEST(Result, AssignOrReturnPropagatesFirstFailure) {
  EXPECT_EQ(*Quarter(12), 3);
  const Result<int> odd = Quarter(6);
  ASSERT_FALSE(odd.ok());
  EXPECT_EQ(odd.status().message(), "3 is odd");
}

TEST(Result, ReturnIfErrorStopsAtFailure) {
  EXPECT_TRUE(CheckBoth(1, 2).ok());
  EXPECT_EQ(CheckBoth(-1, 2).message(), "not positive");
  EXPECT_EQ(CheckBoth(1, -2).message(), "second: not positive");
}

}  // namespace
}  // namespace asbuilt
