#include "core/stage_timing.h"

namespace rovio {

void StageTimes::Append(const StageTimes& other) {
  for (const auto& [stage, list] : other.seconds) {
    std::vector<double>& mine = seconds[stage];
    mine.insert(mine.end(), list.begin(), list.end());
  }
}

ScopedStageTimer::~ScopedStageTimer() {
  if (!times_) return;
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  times_->Add(stage_, elapsed.count());
}

}  // namespace rovio
