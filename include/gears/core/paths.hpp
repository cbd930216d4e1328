/// @file
/// @brief Where gears finds its shipped assets (open hand files, the default model), and file
/// names' extensions.
#pragma once

#include <string>

namespace gears {

/// The assets folder: $GEARS_ASSETS if set, else ../share/gears/assets beside the executable
/// when it is there (an installed program, cmake --install), else the source tree's assets/
/// (compiled in).
std::string assets_dir();
/// assets_dir() + "/" + relative; throws gears::Error naming the path when it does not exist.
std::string asset_path(const std::string& relative);

/// The file name's extension in lower case, with its dot (".glb" for "A/F.GLB"; "" for none).
std::string lower_extension(const std::string& path);

}  // namespace gears
