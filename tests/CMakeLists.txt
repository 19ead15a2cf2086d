include(GoogleTest)

# rovio_add_test(NAME SOURCE LIBS...): one GoogleTest executable registered with CTest.
function(rovio_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
    PROPERTIES ENVIRONMENT "ROVIO_BINARY_DIR=${PROJECT_BINARY_DIR};ROVIO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

rovio_add_test(json_fields_test json_fields_test.cc rovio::core)
rovio_add_test(robot_params_test robot_params_test.cc rovio::core)
rovio_add_test(dataset_test dataset_test.cc rovio::core)
rovio_add_test(camera_model_test camera_model_test.cc rovio::core)
