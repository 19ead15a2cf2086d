# The workbench CLI. (rovio-mapper, the lean runtime, links rovio::core and rovio::eval only.)
add_executable(rovio rovio.cc synth_command.cc)
target_link_libraries(rovio PRIVATE rovio::datasets CLI11::CLI11)
# Calibration commands (calib/): fit-curve, intrinsics.
target_sources(rovio PRIVATE fit_curve_command.cc intrinsics_command.cc)
target_link_libraries(rovio PRIVATE rovio::calib)
target_sources(rovio PRIVATE calibrate_command.cc)  # rovio calibrate
# Colour commands (classify/): train-colors, classify.
target_sources(rovio PRIVATE train_colors_command.cc classify_command.cc)
target_link_libraries(rovio PRIVATE rovio::classify)
# Accuracy reports (eval/, reports/): evaluate, report compare; run.json's hashes (OpenSSL).
target_sources(rovio PRIVATE evaluate_command.cc report_command.cc provenance.cc)
target_link_libraries(rovio PRIVATE rovio::eval rovio::reports OpenSSL::Crypto)
# The simulated Rovio (robot/): sim-server.
target_sources(rovio PRIVATE sim_server_command.cc)
target_link_libraries(rovio PRIVATE rovio::robot)
# Capturing datasets from a Rovio and exploring with it (robot/, core/): capture, explore.
target_sources(rovio PRIVATE capture_command.cc explore_command.cc rovio_connection.cc)
# Importing photographs and labels, checking datasets (datasets/): dataset import-colors|import-calibration|check.
target_sources(rovio PRIVATE dataset_command.cc)
target_link_libraries(rovio PRIVATE rovio::dataset_import)

# The lean runtime mapper: rovio::core, and rovio::eval for scan.json's metrics
# against scene_truth (both OpenCV, Eigen and nlohmann-json only).
add_executable(rovio-mapper rovio_mapper.cc)
target_link_libraries(rovio-mapper PRIVATE rovio::core rovio::eval CLI11::CLI11)
