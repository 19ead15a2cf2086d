# The workbench CLI. (rovio-mapper, the lean runtime, links rovio::core only.)
add_executable(rovio rovio.cc synth_command.cc)
target_link_libraries(rovio PRIVATE rovio::datasets CLI11::CLI11)
