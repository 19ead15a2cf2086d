include(GoogleTest)

# rovio_add_test(NAME SOURCE LIBS...): one GoogleTest executable registered with CTest.
function(rovio_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
    # One value per property: the discovery script splits values at ";", so a list
    # "A=..;B=.." in ENVIRONMENT would keep only A. Hence the second variable by
    # ENVIRONMENT_MODIFICATION (CMake >= 3.22).
    PROPERTIES ENVIRONMENT "ROVIO_BINARY_DIR=${PROJECT_BINARY_DIR}"
               ENVIRONMENT_MODIFICATION "ROVIO_SOURCE_DIR=set:${PROJECT_SOURCE_DIR}")
endfunction()

# The longest test first: ctest -j starts tests in this order, and it mostly
# waits on the simulated robot, so it overlaps the others instead of running last.
rovio_add_test(explore_cli_test explore_cli_test.cc rovio::robot rovio::eval)
add_dependencies(explore_cli_test rovio)  # runs `rovio explore`
# Capturing datasets from a Rovio (robot/capture), against the simulator.
rovio_add_test(capture_cli_test capture_cli_test.cc rovio::robot rovio::calib)
add_dependencies(capture_cli_test rovio)  # runs `rovio capture` and `rovio calibrate`
rovio_add_test(json_fields_test json_fields_test.cc rovio::core)
rovio_add_test(robot_params_test robot_params_test.cc rovio::core)
rovio_add_test(dataset_test dataset_test.cc rovio::core)
rovio_add_test(camera_model_test camera_model_test.cc rovio::core)
rovio_add_test(render_geometry_test render_geometry_test.cc rovio::datasets)
rovio_add_test(scene_test scene_test.cc rovio::datasets)
rovio_add_test(render_surfaces_test render_surfaces_test.cc rovio::datasets)
rovio_add_test(cli_test cli_test.cc rovio::core)
add_dependencies(cli_test rovio)  # runs the real `rovio` binary
rovio_add_test(chessboard_test chessboard_test.cc rovio::datasets)
rovio_add_test(synth_test synth_test.cc rovio::datasets)
rovio_add_test(floor_segmentation_test floor_segmentation_test.cc rovio::datasets)
rovio_add_test(edge_boundary_test edge_boundary_test.cc rovio::datasets)
rovio_add_test(head_agreement_test head_agreement_test.cc rovio::core)
rovio_add_test(free_space_test free_space_test.cc rovio::core)
rovio_add_test(thin_uprights_test thin_uprights_test.cc rovio::datasets)
rovio_add_test(floor_marks_test floor_marks_test.cc rovio::datasets)
rovio_add_test(ranging_test ranging_test.cc rovio::datasets)
rovio_add_test(magnification_ranging_test magnification_ranging_test.cc rovio::datasets rovio::eval)
add_dependencies(magnification_ranging_test rovio rovio-mapper)  # runs `rovio synth` and `rovio-mapper --magnification`
rovio_add_test(rotation_estimation_test rotation_estimation_test.cc rovio::datasets)
rovio_add_test(surf_test surf_test.cc rovio::datasets)
rovio_add_test(occupancy_grid_test occupancy_grid_test.cc rovio::datasets)
rovio_add_test(path_planner_test path_planner_test.cc rovio::datasets)
rovio_add_test(cell_decomposition_planner_test cell_decomposition_planner_test.cc rovio::core)
add_dependencies(cell_decomposition_planner_test rovio-mapper)  # runs `rovio-mapper plan --planner cells|astar`
rovio_add_test(planner_evaluation_test planner_evaluation_test.cc rovio::eval)  # evaluate's planning part
rovio_add_test(ros_map_test ros_map_test.cc rovio::datasets)
rovio_add_test(scan_poses_test scan_poses_test.cc rovio::core)
rovio_add_test(scan_mapper_test scan_mapper_test.cc rovio::datasets rovio::eval)
add_dependencies(scan_mapper_test rovio-mapper rovio)  # checks the binary's libraries; trains colours with `rovio`
rovio_add_test(curve_fit_test curve_fit_test.cc rovio::calib)
add_dependencies(curve_fit_test rovio)  # runs `rovio fit-curve`
# rovio calibrate (calib/): points files, the fits and the pipeline, the command line.
rovio_add_test(points_csv_test points_csv_test.cc rovio::calib)
rovio_add_test(calibration_test calibration_test.cc rovio::calib rovio::datasets)
rovio_add_test(calibrate_cli_test calibrate_cli_test.cc rovio::core)
add_dependencies(calibrate_cli_test rovio)  # runs `rovio calibrate`
rovio_add_test(lens_calibration_test lens_calibration_test.cc rovio::calib rovio::datasets)
add_dependencies(lens_calibration_test rovio)  # runs `rovio intrinsics`
# Colours (classify/, core/color_table, core/target_finding): the table, training, target finding, the commands.
rovio_add_test(color_table_test color_table_test.cc rovio::core)
rovio_add_test(color_training_test color_training_test.cc rovio::classify rovio::datasets)
rovio_add_test(target_finding_test target_finding_test.cc rovio::classify rovio::datasets)
rovio_add_test(classify_cli_test classify_cli_test.cc rovio::classify rovio::datasets)
rovio_add_test(target_shape_test target_shape_test.cc rovio::core)
rovio_add_test(distractor_targets_test distractor_targets_test.cc rovio::classify rovio::datasets)
rovio_add_test(color_choice_test color_choice_test.cc rovio::classify)
add_dependencies(classify_cli_test rovio)  # runs `rovio train-colors` and `rovio classify`
rovio_add_test(eval_metrics_test eval_metrics_test.cc rovio::eval)
rovio_add_test(map_robustness_test map_robustness_test.cc rovio::calib rovio::eval rovio::datasets)
# Reports (reports/): CSV, Markdown and HTML rendering, gnuplot figures, and the page in a headless browser.
rovio_add_test(reports_test reports_test.cc rovio::reports)
rovio_add_test(report_browser_test report_browser_test.cc rovio::reports Threads::Threads)
# rovio evaluate and rovio report compare (eval/, reports/): the commands, their outputs, the report in a browser.
rovio_add_test(evaluate_cli_test evaluate_cli_test.cc rovio::eval rovio::datasets Threads::Threads)
add_dependencies(evaluate_cli_test rovio)  # runs `rovio evaluate`, `rovio train-colors`, `rovio report compare`
# The Rovio's HTTP API (robot/): the report parser, the motion model, the client
# against the simulated Rovio and misbehaving servers, load and abuse, `rovio sim-server`.
rovio_add_test(rovio_report_test rovio_report_test.cc rovio::robot)
rovio_add_test(sim_motion_test sim_motion_test.cc rovio::robot)
rovio_add_test(rovio_client_test rovio_client_test.cc rovio::robot)
rovio_add_test(sim_rovio_load_test sim_rovio_load_test.cc rovio::robot)
rovio_add_test(sim_server_cli_test sim_server_cli_test.cc rovio::robot)
add_dependencies(sim_server_cli_test rovio)  # runs `rovio sim-server`
# Importing real material (datasets/: LabelMe, COCO, mask folders, calibration names and tables, dataset check).
rovio_add_test(dataset_import_test dataset_import_test.cc rovio::dataset_import)
rovio_add_test(dataset_cli_test dataset_cli_test.cc rovio::core)
add_dependencies(dataset_cli_test rovio)  # runs `rovio dataset ...` and `rovio train-colors`
rovio_add_test(fuzz_regression_test fuzz_regression_test.cc rovio_fuzz_targets)  # tests/fuzz/regressions and seeds through the fuzz targets (docs/fuzzing.md)
# Crash-safe writes and one writer per output (core/atomic_file, core/output_lock; docs/outputs.md).
rovio_add_test(crash_safe_writes_test crash_safe_writes_test.cc rovio::robot rovio::reports rovio::datasets)
rovio_add_test(output_lock_test output_lock_test.cc rovio::core)
add_dependencies(output_lock_test rovio rovio-mapper)  # runs `rovio synth`, `rovio calibrate`, `rovio-mapper`
# Bounded resources (core/input_limits.h; docs/limits.md): oversized images, manifests, CSV and JSON generated at test time.
rovio_add_test(input_limits_test input_limits_test.cc rovio::dataset_import rovio::calib)
add_dependencies(input_limits_test rovio rovio-mapper)  # runs `rovio fit-curve`, `rovio dataset import-calibration`, `rovio-mapper`

# Tests that catch bugs at the edges (issue 14, docs/testing.md; scripts/mutants.sh checks they do):
# rovio-mapper's outputs read back, committed parameter-file examples, CLI options checked against truth.
rovio_add_test(mapper_outputs_test mapper_outputs_test.cc rovio::datasets)
add_dependencies(mapper_outputs_test rovio-mapper)  # runs `rovio-mapper` and `rovio-mapper plan`
rovio_add_test(params_examples_test params_examples_test.cc rovio::calib)
rovio_add_test(cli_options_test cli_options_test.cc rovio::classify rovio::datasets)
add_dependencies(cli_options_test rovio)  # runs `rovio calibrate`, `synth`, `train-colors`, `classify`
