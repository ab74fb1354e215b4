# Pure logic of the DDS layer (no participant).
exo_test(test_dds_sequence_tracker SOURCES sequence_tracker_test.cpp LIBS exo_dds LABELS unit TIMEOUT 20)
exo_test(test_dds_transport_config SOURCES transport_config_test.cpp LIBS exo_dds LABELS unit TIMEOUT 20)
exo_test(test_dds_network_hygiene SOURCES network_hygiene_test.cpp LIBS exo_dds LABELS unit TIMEOUT 20)
exo_test(test_dds_writer_binding SOURCES writer_binding_test.cpp LIBS exo_dds LABELS unit TIMEOUT 20)
# Real participants on a private domain over loopback/SHM (label dds), including two spawned
# child processes. Each case waits at most a few seconds; the whole binary runs in ~4-7 s.
exo_test(test_dds_context SOURCES dds_test_support.cpp context_test.cpp
         LIBS exo_dds LABELS dds threaded TIMEOUT 20)
# Two participants of one process: intra-process delivery (the reader's callback runs in the
# writer's call), and a transport on another thread when it is turned off (exo-chain relies on it).
exo_test(test_dds_intraprocess SOURCES dds_test_support.cpp intraprocess_test.cpp
         LIBS exo_dds exo_idl LABELS dds threaded TIMEOUT 30)
# DDS-Security between real participants (the build tree's credentials, a rogue CA made by the
# test, a participant without credentials): who can command, who is refused and counted.
exo_test(test_dds_security SOURCES dds_test_support.cpp security_test.cpp
         LIBS exo_dds exo_idl LABELS dds TIMEOUT 90)
add_dependencies(test_dds_security exo_security_credentials)
# Not a test: DDS round trip between two processes, SHM vs UDP (deploy/exo bench runs the pair).
exo_benchmark(bench_dds_round_trip SOURCES dds_round_trip_benchmark.cpp
  LIBS exo_service exo_dds exo_idl nlohmann_json::nlohmann_json)
if(TARGET bench_dds_round_trip)
  target_compile_definitions(bench_dds_round_trip PRIVATE
    EXO_ROUND_TRIP_QOS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/round_trip_qos.xml")
endif()
