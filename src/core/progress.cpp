/// @file
/// @brief Terminal progress bar.
#include "gears/core/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "gears/core/log.hpp"

namespace gears {

std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(std::fmod(s, 3600) / 60));
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60),
                  static_cast<int>(std::fmod(s, 60)));
  } else {
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  }
  return buf;
}

ProgressBar::ProgressBar(int64_t total, std::string label, std::string unit)
    : m_total(total),
      m_label(std::move(label)),
      m_unit(std::move(unit)),
      m_start(std::chrono::steady_clock::now()),
      m_last_draw(m_start),
      m_tty(isatty(fileno(stderr)) != 0) {}

ProgressBar::~ProgressBar() {
  finish();
}

double ProgressBar::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
}

void ProgressBar::tick(int64_t n) {
  m_done += n;
  const auto now = std::chrono::steady_clock::now();
  if (m_tty && now - m_last_draw > std::chrono::milliseconds(100)) {
    m_last_draw = now;
    draw(false);
  }
}

void ProgressBar::set_postfix(const std::string& text) {
  m_postfix = text;
}

void ProgressBar::finish() {
  if (m_finished) return;
  m_finished = true;
  draw(true);
}

void ProgressBar::draw(bool final_draw) {
  if (quiet()) return;
  if (!m_tty && !final_draw) return;
  const double t = elapsed_seconds();
  const double rate = t > 0 ? m_done / t : 0.0;
  const double frac = m_total > 0 ? std::min(1.0, static_cast<double>(m_done) / m_total) : 0.0;
  const double eta = rate > 0 && m_total > 0 ? (m_total - m_done) / rate : NAN;
  constexpr int kWidth = 28;
  std::string bar(kWidth, ' ');
  const int filled = static_cast<int>(frac * kWidth);
  for (int i = 0; i < filled; ++i) bar[i] = '#';
  std::fprintf(stderr, "%s%s [%s] %lld/%lld %.1f %s/s %s %s%s%s", m_tty ? "\r\033[K" : "",
               m_label.c_str(), bar.c_str(), static_cast<long long>(m_done),
               static_cast<long long>(m_total), rate, m_unit.c_str(), final_draw ? "in" : "ETA",
               format_duration(final_draw ? t : eta).c_str(), m_postfix.empty() ? "" : " | ",
               m_postfix.c_str());
  if (final_draw) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace gears
