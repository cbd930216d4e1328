// Numbers and file names as text: the helpers messages and reports share.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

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

TEST(Format, NearestSpellingFindsTheMisspeltName) {
  const std::vector<std::string> keys = {"fps", "side", "obj_mesh", "obj_mesh_unit", "wrist_pos"};
  EXPECT_EQ(nearest_spelling("fsp", keys), "fps");    // one swap
  EXPECT_EQ(nearest_spelling("sied", keys), "side");  // one swap
  EXPECT_EQ(nearest_spelling("obj_mesh_units", keys), "obj_mesh_unit");
  EXPECT_EQ(nearest_spelling("Wrist_Poss", keys), "wrist_pos");  // case ignored
  EXPECT_EQ(nearest_spelling("colour", keys), "");               // nothing near
  EXPECT_EQ(did_you_mean("sied", keys), " (did you mean 'side'?)");
  EXPECT_EQ(did_you_mean("colour", keys), "");
}

TEST(Paths, LowerExtensionKeepsTheDotAndLowersTheCase) {
  EXPECT_EQ(lower_extension("a/b/F.GLB"), ".glb");
  EXPECT_EQ(lower_extension("scan.Obj"), ".obj");
  EXPECT_EQ(lower_extension("dir.v2/README"), "");
  EXPECT_EQ(lower_extension("clip.tar.GZ"), ".gz");
}

}  // namespace
}  // namespace gears
