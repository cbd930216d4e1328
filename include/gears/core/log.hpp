/// @file
/// @brief Logging (spdlog to stderr) and the global quiet switch shared with progress bars.
#pragma once

#include <string>

namespace gears {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

/// Sets the minimum level printed; --quiet maps to kWarn, --verbose to kDebug.
void set_log_level(LogLevel level);
/// True when --quiet was given: progress bars stay silent.
bool quiet();
void set_quiet(bool q);

void log_debug(const std::string& msg);
void log_info(const std::string& msg);
void log_warn(const std::string& msg);
void log_error(const std::string& msg);

}  // namespace gears
