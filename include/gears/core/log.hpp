/// @file
/// @brief Logging (spdlog to stderr) and the global quiet switch shared with progress bars.
#pragma once

#include <string>

namespace gears {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

/// Sets the minimum level printed; --quiet maps to kWarn, --verbose to kDebug.
void set_log_level(LogLevel level);
/// The minimum level printed now.
LogLevel log_level();

/// Raises the minimum level printed to at least `level` while it lives (e.g. when a command
/// prints the warnings of what it reads itself), then restores it.
class ScopedLogLevel {
 public:
  explicit ScopedLogLevel(LogLevel level) : m_was(log_level()) {
    if (level > m_was) set_log_level(level);
  }
  ~ScopedLogLevel() { set_log_level(m_was); }
  ScopedLogLevel(const ScopedLogLevel&) = delete;
  ScopedLogLevel& operator=(const ScopedLogLevel&) = delete;

 private:
  LogLevel m_was;
};
/// True when --quiet was given: progress bars stay silent.
bool quiet();
void set_quiet(bool q);

void log_debug(const std::string& msg);
void log_info(const std::string& msg);
void log_warn(const std::string& msg);
void log_error(const std::string& msg);

}  // namespace gears
