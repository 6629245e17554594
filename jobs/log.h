#pragma once
// Structured logs: one JSON object a line on stderr, with "time" (ISO 8601, UTC), "level",
// "event" and the event's fields; every line about a job carries its "job" id, so
// `grep '"job":"<id>"'` (or jq) follows one job through the server, the executor and the bake.
#include <nlohmann/json.hpp>

#include <string_view>

namespace rad::jobs {

enum class LogLevel { info, warning, error };

void logEvent(std::string_view event, nlohmann::json fields = nlohmann::json::object(),
              LogLevel level = LogLevel::info);

}  // namespace rad::jobs
