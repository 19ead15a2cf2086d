#pragma once

// Hand-drawn occupancy maps for the planner tests: a lattice of kMapCell-metre
// cells (0.125 m, exact in binary) with a corner at the world origin.

#include <opencv2/core.hpp>

#include <cstdint>

#include "core/occupancy_grid.h"

namespace rovio {

inline constexpr double kMapCell = 0.125;
inline constexpr uint8_t kFree = static_cast<uint8_t>(CellState::kFree);
inline constexpr uint8_t kOccupied = static_cast<uint8_t>(CellState::kOccupied);
inline constexpr uint8_t kUnknown = static_cast<uint8_t>(CellState::kUnknown);

struct MapDrawing {
  MapDrawing(int cols, int rows, uint8_t fill = kFree) : states(rows, cols, fill) {}
  // Cells col0..col1 x row0..row1, inclusive.
  MapDrawing& Fill(int col0, int row0, int col1, int row1, uint8_t state) {
    states(cv::Rect(col0, row0, col1 - col0 + 1, row1 - row0 + 1)).setTo(state);
    return *this;
  }
  // A wall of occupied cells all round.
  MapDrawing& Border() {
    return Fill(0, 0, states.cols - 1, 0, kOccupied)
        .Fill(0, states.rows - 1, states.cols - 1, states.rows - 1, kOccupied)
        .Fill(0, 0, 0, states.rows - 1, kOccupied)
        .Fill(states.cols - 1, 0, states.cols - 1, states.rows - 1, kOccupied);
  }
  OccupancyGrid Grid() const {
    return OccupancyGrid::FromStates(GridGeometry{0.0, 0.0, kMapCell, states.cols, states.rows}, states);
  }
  cv::Mat1b states;
};

}  // namespace rovio
