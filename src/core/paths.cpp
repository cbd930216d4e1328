/// @file
/// @brief Asset lookup.
#include "gears/core/paths.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>

#include "gears/core/error.hpp"

namespace fs = std::filesystem;

namespace gears {

std::string assets_dir() {
  if (const char* env = std::getenv("GEARS_ASSETS"); env && *env) return env;
  // An installed program (cmake --install) reads its own copy, DIR/share/gears/assets beside
  // DIR/bin; a program in the build tree reads the source tree's.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path installed =
      ec ? fs::path()
         : (exe.parent_path() / ".." / "share" / "gears" / "assets").lexically_normal();
  if (!installed.empty() && fs::is_directory(installed, ec)) return installed.string();
#ifdef GEARS_SOURCE_ASSETS
  if (fs::is_directory(GEARS_SOURCE_ASSETS, ec)) return GEARS_SOURCE_ASSETS;
#endif
  return installed.empty() ? "assets" : installed.string();
}

std::string asset_path(const std::string& relative) {
  const fs::path p = fs::path(assets_dir()) / relative;
  GEARS_CHECK(fs::exists(p), "asset '", relative, "' not found at ", p.string(),
              "; set GEARS_ASSETS to the gears assets folder");
  return p.string();
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace gears
