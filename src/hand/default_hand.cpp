/// @file
/// @brief The default hand.
#include "gears/hand/default_hand.hpp"

#include "gears/core/error.hpp"
#include "gears/core/paths.hpp"

namespace gears {

HandModel load_hand_or_default(const std::string& path, const std::string& side) {
  GEARS_CHECK(side == "right" || side == "left", "hand side must be 'right' or 'left', got '", side,
              "'");
  HandModel model =
      HandModel::load(path.empty() ? asset_path("hands/open_" + side + ".npz") : path);
  return model.side == side ? model : model.mirrored();
}

}  // namespace gears
