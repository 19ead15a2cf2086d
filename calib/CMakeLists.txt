# calib: Ceres fits of the robot's camera and ranging parameters.
add_library(rovio_calib
  curve_fit.cc
  lens_calibration.cc
  # rovio calibrate (points, floor model, field of view, model comparison, pipeline)
  floor_model_fit.cc
  hfov_calibration.cc
  points_csv.cc
  model_comparison.cc
  calibration.cc
  # its report for people (reports/: HTML, Markdown, CSV, gnuplot figures)
  calibration_report.cc
)
add_library(rovio::calib ALIAS rovio_calib)
target_link_libraries(rovio_calib PUBLIC rovio::core rovio::reports Ceres::ceres opencv_calib3d)
