# exo_service: the node runtime of every service main (options, logging, signals, systemd,
# DDS context, periodic status, exit codes; node.hpp).
exo_library(exo_service SOURCES composition.cpp node.cpp service_options.cpp service_runtime.cpp
  LIBS exo_dds CLI11::CLI11 yaml-cpp spdlog::spdlog PkgConfig::SYSTEMD)
