#pragma once

// Wall-clock time per stage of a pipeline (decode, obstacles, ranging,
// rotation, grid, targets), one entry per frame or step, for the timing
// section of a report. Timings never feed a result.

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace rovio {

struct StageTimes {
  std::map<std::string, std::vector<double>> seconds;  // stage -> one duration per call

  void Add(const std::string& stage, double s) { seconds[stage].push_back(s); }
  void Append(const StageTimes& other);
};

// Adds the time from construction to destruction to `times[stage]` (nothing
// when `times` is null).
class ScopedStageTimer {
 public:
  ScopedStageTimer(StageTimes* times, const char* stage)
      : times_(times), stage_(stage), start_(std::chrono::steady_clock::now()) {}
  ~ScopedStageTimer();
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

 private:
  StageTimes* times_;
  const char* stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace rovio
