/// @file
/// @brief The journal of an evaluation: the rows of every finished clip, one line each, written
/// as the run goes, so that a killed `gears eval` continues where it stopped.
#pragma once

#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "gears/eval/evaluate.hpp"

namespace gears {

class EvalJournal {
 public:
  /// Opens the journal at `path` for the run described by `identity` (any text that changes
  /// when the run would give other rows: dataset, split, methods, options, models). A journal
  /// of the same run keeps its clips (a line torn by the kill is dropped); one of another run,
  /// or none, starts empty.
  EvalJournal(std::string path, std::string identity);

  /// The rows of a clip finished earlier, or nullptr.
  const std::vector<SequenceMetrics>* done(const std::string& sequence) const;
  /// Clips finished earlier.
  int size() const { return static_cast<int>(m_done.size()); }
  /// Records a finished clip's rows (written and flushed at once).
  void add(const std::string& sequence, const std::vector<SequenceMetrics>& rows);

 private:
  std::string m_path;
  std::map<std::string, std::vector<SequenceMetrics>> m_done;
  std::ofstream m_out;
};

}  // namespace gears
