#include "jobs/log.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

namespace rad::jobs {

void logEvent(std::string_view event, nlohmann::json fields, LogLevel level) {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[96];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, static_cast<int>(millis));
  nlohmann::json line = {{"time", stamp},
                         {"level", level == LogLevel::info ? "info" : level == LogLevel::warning ? "warning" : "error"},
                         {"event", event}};
  if (fields.is_object()) line.update(fields);
  // One fwrite of the whole line: lines from several threads never interleave.
  const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

}  // namespace rad::jobs
