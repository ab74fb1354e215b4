# exo-monitor: metrics, CSV, PNG and summary.json of a running cluster. The core (metrics) and
# the report (files, figures, JSON) are a library so the tests run exactly what the service runs.
# The live page (--http) is part of the library too, so its tests serve what the service serves.
exo_library(exo_monitor_core SOURCES monitor_core.cpp monitor_report.cpp live_page.cpp
  live_page_assets.cpp
  LIBS exo_metrics exo_plot exo_io nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB Threads::Threads)
target_include_directories(exo_monitor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-monitor SOURCES main.cpp LIBS exo_monitor_core exo_service exo_rt exo_dds exo_idl)
