# exo-can-fault's pure part: what the injector does to a frame stream, checked with the
# receivers' own FrameDecoder.
if(TARGET exo_can_fault)
  exo_test(test_can_fault_injector SOURCES can_fault_injector_test.cpp LIBS exo_can_fault
           LABELS unit TIMEOUT 30)
endif()
