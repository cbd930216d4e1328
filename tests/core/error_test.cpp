// run_reporting_errors: how a program using gears ends on bad input and on a bug.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "gears/core/error.hpp"

namespace gears {
namespace {

TEST(Error, AProgramBodyEndsWithTheCodeOfWhatWentWrong) {
  EXPECT_EQ(run_reporting_errors([] { return 0; }), 0);
  EXPECT_EQ(run_reporting_errors([] { return 7; }), 7);  // the body's own code
  testing::internal::CaptureStderr();
  EXPECT_EQ(run_reporting_errors([]() -> int { GEARS_FAIL("task.json: key 'fps' is ", -1); }), 2);
  EXPECT_EQ(run_reporting_errors([]() -> int { throw std::logic_error("a bug"); }), 3);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("error: task.json: key 'fps' is -1\n"), std::string::npos) << err;
  EXPECT_NE(err.find("internal error: a bug\n"), std::string::npos) << err;
}

}  // namespace
}  // namespace gears
