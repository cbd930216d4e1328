/// @file
/// @brief EvalJournal: a header line with the run's identity, then one line per finished clip
/// ({"sequence": …, "rows": [sequence rows as report_json writes them]}).
#include "gears/eval/journal.hpp"

#include <nlohmann/json.hpp>

#include "gears/core/error.hpp"
#include "gears/io/atomic_file.hpp"
#include "report_rows.hpp"

namespace gears {

namespace {

/// 2: rows carry the phase bins (a journal of rows without them is not taken: they would
/// leave the summaries' phase bins short of those clips).
constexpr const char* kFormat = "gears-eval-journal-2";

std::string header_line(const std::string& identity) {
  return nlohmann::json{{"format", kFormat}, {"run", identity}}.dump();
}

std::string clip_line(const std::string& sequence, const std::vector<SequenceMetrics>& rows) {
  nlohmann::json j = {{"sequence", sequence}, {"rows", nlohmann::json::array()}};
  for (const SequenceMetrics& r : rows) j["rows"].push_back(eval_detail::sequence_row_json(r));
  return j.dump();
}

/// The clips of a journal's lines (after the header); stops at the first line that does not
/// parse, which only the last line, torn by a kill, can be.
std::map<std::string, std::vector<SequenceMetrics>> read_clips(std::istream& in,
                                                               const std::string& path) {
  std::map<std::string, std::vector<SequenceMetrics>> clips;
  std::string line;
  while (std::getline(in, line)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      std::vector<SequenceMetrics> rows;
      for (const nlohmann::json& r : j.at("rows"))
        rows.push_back(eval_detail::sequence_row_from_json(r, path));
      clips[j.at("sequence").get<std::string>()] = std::move(rows);
    } catch (const std::exception&) {
      break;
    }
  }
  return clips;
}

}  // namespace

EvalJournal::EvalJournal(std::string path, std::string identity) : m_path(std::move(path)) {
  const std::string header = header_line(identity);
  {
    std::ifstream in(m_path);
    std::string first;
    if (in && std::getline(in, first) && first == header) m_done = read_clips(in, m_path);
  }
  // Rewrite what is kept (no torn line for the next one to run on from), then append.
  std::string kept = header + "\n";
  for (const auto& [sequence, rows] : m_done) kept += clip_line(sequence, rows) + "\n";
  write_file_atomic(m_path, kept);
  m_out.open(m_path, std::ios::app);
  GEARS_CHECK(m_out.is_open(), m_path, ": cannot append to the eval journal");
}

const std::vector<SequenceMetrics>* EvalJournal::done(const std::string& sequence) const {
  const auto it = m_done.find(sequence);
  return it == m_done.end() ? nullptr : &it->second;
}

void EvalJournal::add(const std::string& sequence, const std::vector<SequenceMetrics>& rows) {
  m_out << clip_line(sequence, rows) << '\n';
  m_out.flush();
  GEARS_CHECK(m_out.good(), m_path, ": cannot write to the eval journal");
}

}  // namespace gears
