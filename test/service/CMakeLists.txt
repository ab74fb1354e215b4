# The node runtime (common/service/node.hpp): its exit-code map in-process, then the same map
# for every service executable (a bad QoS file, QoS profile or DDS domain exits 2; none of these
# cases gets as far as creating a participant, so nothing goes on the network).
exo_test(test_service_node SOURCES node_test.cpp LIBS exo_service LABELS unit threaded TIMEOUT 30)
set(EXO_SERVICE_EXECUTABLES exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor
    exo-sim-nodes)
exo_test(test_service_exit_codes
         SOURCES exit_codes_test.cpp ${PROJECT_SOURCE_DIR}/test/services/estimator/service_test_support.cpp
         LIBS exo_dds exo_idl exo_test_child_process LABELS dds TIMEOUT 120)
add_dependencies(test_service_exit_codes ${EXO_SERVICE_EXECUTABLES})
target_compile_definitions(test_service_exit_codes PRIVATE EXO_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
# Several nodes in one process (common/service/composition.hpp): stop requests per component,
# one READY=1 / WATCHDOG=1 for all (a fake NOTIFY_SOCKET), the default logger left alone.
exo_test(test_service_composition SOURCES composition_test.cpp LIBS exo_service LABELS unit threaded TIMEOUT 30)
# Configuration through the seven service processes (label fault; no DDS: --print-config and a
# rejected configuration exit before any participant): every shipped config loads and round-trips,
# the command line wins over the file, every bad-configuration case is exit 2 with one line.
exo_test(test_service_config SOURCES config_test.cpp LIBS yaml-cpp LABELS fault TIMEOUT 180)
add_dependencies(test_service_config ${EXO_SERVICE_EXECUTABLES})
target_compile_definitions(test_service_config PRIVATE EXO_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
