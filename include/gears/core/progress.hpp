/// @file
/// @brief A terminal progress bar with rate and ETA; silent when stderr is not a TTY or with
/// --quiet (then it prints one summary line at the end unless quiet).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace gears {

class ProgressBar {
 public:
  /// `total` steps of work called `label`; `unit` names a step in the rate ("it", "grasps").
  ProgressBar(int64_t total, std::string label, std::string unit = "it");
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Advances by n steps and redraws at most ten times a second.
  void tick(int64_t n = 1);
  /// Extra text after the bar, e.g. "loss 0.012".
  void set_postfix(const std::string& text);
  /// Draws the final state and ends the line; called by the destructor if not before.
  void finish();

  int64_t done() const { return m_done; }
  double elapsed_seconds() const;

 private:
  void draw(bool final_draw);

  int64_t m_total;
  int64_t m_done = 0;
  std::string m_label, m_unit, m_postfix;
  std::chrono::steady_clock::time_point m_start, m_last_draw;
  bool m_tty;
  bool m_finished = false;
};

/// Formats seconds as "1h02m", "3m05s" or "12.3s".
std::string format_duration(double seconds);

}  // namespace gears
