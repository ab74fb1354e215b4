exo_test(test_can_protocol SOURCES protocol_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_can LABELS unit)
# The DBC reader is test-only: it checks deploy/can/hualex.dbc against the codec and the bus load.
exo_test(test_can_dbc SOURCES dbc_test.cpp dbc.cpp LIBS exo_can LABELS unit)
exo_test(test_can_udp_bus SOURCES udp_can_bus_test.cpp LIBS exo_can LABELS unit)
exo_test(test_can_socketcan SOURCES socket_can_bus_test.cpp LIBS exo_can LABELS unit)
exo_test(test_can_candump SOURCES candump_log_test.cpp LIBS exo_can LABELS unit
         SKIPPABLE CandumpLog.InterchangesWithCanUtilsConverters)
