# exo_service: the node runtime of every service main (options, logging, signals, real time,
# systemd, DDS context, periodic status, exit codes; node.hpp), also for several nodes in one
# process (composition.hpp).
exo_library(exo_service
  SOURCES composition.cpp node.cpp realtime_setup.cpp service_options.cpp service_runtime.cpp
  LIBS exo_dds exo_realtime exo_rt CLI11::CLI11 yaml-cpp spdlog::spdlog PkgConfig::SYSTEMD)
