# core: the runtime. Depends on OpenCV, Eigen and nlohmann-json only (never Ceres or libsvm).
add_library(rovio_core
  allocator_tuning.cc
  atomic_file.cc
  base_row_extraction.cc
  bearing.cc
  camera_model.cc
  cell_decomposition_planner.cc
  color_table.cc
  dataset.cc
  delimited_rows.cc
  edge_boundary.cc
  error.cc
  floor_segmentation.cc
  floor_marks.cc
  free_space.cc
  grey_image.cc
  head_agreement.cc
  json_fields.cc
  lost_turn.cc
  magnification_ranging.cc
  map_output.cc
  output_lock.cc
  navigation.cc
  occupancy_grid.cc
  path_planner.cc
  ranging.cc
  robot_params.cc
  ros_map.cc
  rotation_estimation.cc
  scan_mapper.cc
  scan_matching.cc
  scan_poses.cc
  scan_set.cc
  scan_targets.cc
  segments.cc
  stage_timing.cc
  step_perception.cc
  surf.cc
  text_format.cc
  thin_uprights.cc
  target_finding.cc
  target_shape.cc
)
add_library(rovio::core ALIAS rovio_core)
target_link_libraries(rovio_core PUBLIC
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_features2d opencv_flann
  Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(rovio_core PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
