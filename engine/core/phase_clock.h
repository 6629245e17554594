#pragma once
// Wall and CPU time of each phase of a bake, in the order they ran: report.json's `timings`.
#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <string>

namespace rad {

class PhaseClock {
 public:
  // `on_start` hears the name of each phase as it begins (the job runner shows it).
  explicit PhaseClock(std::function<void(const std::string&)> on_start = {}) : on_start_(std::move(on_start)) {}
  void start(std::string name);
  void stop();
  const nlohmann::json& phases() const { return phases_; }

 private:
  std::function<void(const std::string&)> on_start_;
  std::string name_;
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_ = 0.0;
  nlohmann::json phases_ = nlohmann::json::array();
};

}  // namespace rad
