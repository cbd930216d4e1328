/// @file
/// @brief Inside eval: one sequence row of a report as JSON (as report_json writes it under
/// "sequences") and back, for the journal of a run (eval/journal.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "gears/eval/evaluate.hpp"

namespace gears::eval_detail {

nlohmann::json sequence_row_json(const SequenceMetrics& row);
/// Throws gears::Error naming `where` and the key on a malformed row.
SequenceMetrics sequence_row_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace gears::eval_detail
