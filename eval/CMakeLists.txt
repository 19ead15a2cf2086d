# eval: accuracy metrics against the synthetic world's ground truth.
add_library(rovio_eval map_metrics.cc)
add_library(rovio::eval ALIAS rovio_eval)
target_link_libraries(rovio_eval PUBLIC rovio::core)
