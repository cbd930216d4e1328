/// @file
/// @brief spdlog-backed logging to stderr.
#include "gears/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>

namespace gears {

namespace {
std::atomic<bool> g_quiet{false};

spdlog::logger& logger() {
  static std::shared_ptr<spdlog::logger> instance = [] {
    auto l = spdlog::stderr_color_mt("gears");
    l->set_pattern("%^[%l]%$ %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *instance;
}
}  // namespace

void set_log_level(LogLevel level) {
  static const spdlog::level::level_enum map[] = {spdlog::level::debug, spdlog::level::info,
                                                  spdlog::level::warn, spdlog::level::err};
  logger().set_level(map[static_cast<int>(level)]);
}

LogLevel log_level() {
  switch (logger().level()) {
    case spdlog::level::trace:
    case spdlog::level::debug:
      return LogLevel::kDebug;
    case spdlog::level::info:
      return LogLevel::kInfo;
    case spdlog::level::warn:
      return LogLevel::kWarn;
    default:
      return LogLevel::kError;
  }
}

bool quiet() {
  return g_quiet.load();
}
void set_quiet(bool q) {
  g_quiet = q;
  if (q) set_log_level(LogLevel::kWarn);
}

void log_debug(const std::string& msg) {
  logger().debug(msg);
}
void log_info(const std::string& msg) {
  logger().info(msg);
}
void log_warn(const std::string& msg) {
  logger().warn(msg);
}
void log_error(const std::string& msg) {
  logger().error(msg);
}

}  // namespace gears
