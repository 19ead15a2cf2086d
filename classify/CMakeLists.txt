# classify: colour training with libsvm (the workbench only; the runtime reads the compiled table from core/).
add_library(rovio_classify
  color_features.cc
  pixel_samples.cc
  svm_training.cc
  color_metrics.cc
  color_table_builder.cc
  color_training.cc
  color_report.cc
  # rovio train-colors' report for people (reports/)
  color_training_report.cc
  target_truth.cc
  target_shape_metrics.cc
)
add_library(rovio::classify ALIAS rovio_classify)
target_link_libraries(rovio_classify PUBLIC rovio::core rovio::eval rovio::reports libsvm::libsvm opencv_flann Threads::Threads)
