# exo-gateway: CAN <-> DDS for the node controllers (core library + thin DDS shell).
exo_library(exo_gateway_core SOURCES gateway_core.cpp LIBS exo_can exo_metrics)
target_include_directories(exo_gateway_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The shell (main.cpp, entry point gateway_main, and its recorder) is a library for exo-gateway and
# exo-chain. exo_allocation_counter replaces the process's allocation functions
# (--count-allocations).
exo_library(exo_gateway_component
  SOURCES main.cpp frame_recorder.cpp
  LIBS exo_gateway_core exo_service exo_realtime exo_allocation_counter exo_dds exo_idl exo_can
       exo_hualex exo_rig Threads::Threads)
target_include_directories(exo_gateway_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-gateway SOURCES process_main.cpp LIBS exo_gateway_component)
