// Numbers and file names as text: the helpers messages and reports share.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gears/core/format.hpp"
#include "gears/core/paths.hpp"

namespace gears {
namespace {

TEST(Format, FixedRoundsToTheGivenDecimals) {
  EXPECT_EQ(fixed(1.753859, 2), "1.75");
  EXPECT_EQ(fixed(1.755001, 2), "1.76");
  EXPECT_EQ(fixed(12.0, 3), "12.000");
  EXPECT_EQ(fixed(std::numeric_limits<double>::quiet_NaN(), 1), "nan");
}

TEST(Paths, LowerExtensionKeepsTheDotAndLowersTheCase) {
  EXPECT_EQ(lower_extension("a/b/F.GLB"), ".glb");
  EXPECT_EQ(lower_extension("scan.Obj"), ".obj");
  EXPECT_EQ(lower_extension("dir.v2/README"), "");
  EXPECT_EQ(lower_extension("clip.tar.GZ"), ".gz");
}

}  // namespace
}  // namespace gears
