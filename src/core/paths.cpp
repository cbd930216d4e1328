/// @file
/// @brief Asset lookup.
#include "gears/core/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "gears/core/error.hpp"

namespace fs = std::filesystem;

namespace gears {

std::string assets_dir() {
  if (const char* env = std::getenv("GEARS_ASSETS"); env && *env) return env;
#ifdef GEARS_SOURCE_ASSETS
  if (fs::is_directory(GEARS_SOURCE_ASSETS)) return GEARS_SOURCE_ASSETS;
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    return (exe.parent_path() / ".." / "share" / "gears" / "assets").lexically_normal().string();
  return "assets";
}

std::string asset_path(const std::string& relative) {
  const fs::path p = fs::path(assets_dir()) / relative;
  GEARS_CHECK(fs::exists(p), "asset '", relative, "' not found at ", p.string(),
              "; set GEARS_ASSETS to the gears assets folder");
  return p.string();
}

}  // namespace gears
