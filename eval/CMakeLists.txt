# eval: every accuracy metric against truth (synthetic or measured); OpenCV, Eigen and nlohmann-json only.
add_library(rovio_eval
  error_stats.cc
  range_error.cc
  rotation_error.cc
  map_comparison.cc
  map_result_comparison.cc
  color_metrics.cc
  map_metrics.cc
  magnification_error.cc
  planner_comparison.cc  # the map section's planning: A* and the cell planner against the truth
  # rovio evaluate: every section against the dataset's truth
  evaluation.cc
)
add_library(rovio::eval ALIAS rovio_eval)
target_link_libraries(rovio_eval PUBLIC rovio::core)
