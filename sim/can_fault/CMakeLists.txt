# exo-can-fault: the fault-injecting stand-in between two CAN bus segments (nodes | gateway), for
# the CAN fault tests (test/fault/can_fault_process_test.cpp) and by hand.
exo_library(exo_can_fault SOURCES can_fault_injector.cpp LIBS exo_can)

exo_executable(exo-can-fault
  SOURCES main.cpp
  LIBS exo_can_fault exo_realtime CLI11::CLI11 Threads::Threads)
