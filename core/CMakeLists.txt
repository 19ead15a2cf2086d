# core: the runtime. Depends on OpenCV, Eigen and nlohmann-json only (never Ceres or libsvm).
add_library(rovio_core
  atomic_file.cc
  camera_model.cc
  dataset.cc
  error.cc
  json_fields.cc
  robot_params.cc
)
add_library(rovio::core ALIAS rovio_core)
target_link_libraries(rovio_core PUBLIC
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
  Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(rovio_core PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
