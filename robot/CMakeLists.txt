# robot: the Rovio's HTTP API: the client, the report parser, and the simulated
# Rovio that serves the synthetic world (datasets/) behind the same API.
add_library(rovio_robot
  capture.cc
  explore.cc
  rovio_client.cc
  rovio_report.cc
  sim_motion.cc
  sim_control.cc
  sim_rovio.cc
)
add_library(rovio::robot ALIAS rovio_robot)
# PkgConfig::HTTPLIB carries the CPPHTTPLIB_*_SUPPORT definitions the Debian
# library was built with: httplib.h's classes must be compiled with the same ones.
target_link_libraries(rovio_robot PUBLIC rovio::datasets PkgConfig::HTTPLIB Threads::Threads)
