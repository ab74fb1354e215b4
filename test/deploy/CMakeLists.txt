exo_test(test_systemd_units SOURCES systemd_units_test.cpp LABELS unit
         SKIPPABLE SystemdUnits.EveryServiceAndTargetPassesSystemdAnalyzeVerify
                   SystemdUnits.VerifyRejectsABrokenUnit)
exo_test(test_deploy_files SOURCES deploy_files_test.cpp LIBS yaml-cpp LABELS unit)
# The units and configs name the executables: build them first.
foreach(exe exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor exo-sim-nodes exo-chain)
  if(TARGET ${exe})
    add_dependencies(test_systemd_units ${exe})
    add_dependencies(test_deploy_files ${exe})
  endif()
endforeach()
# deploy/exo bench --quick without the demos (micro-benchmarks, simulation speed, DDS ping-pong):
# the JSON and markdown it writes. It starts DDS processes (in their own network namespace when
# possible, on domains 230/231).
if(EXO_BUILD_BENCHMARKS)
  exo_test(test_bench_smoke SOURCES bench_smoke_test.cpp LIBS nlohmann_json::nlohmann_json
           LABELS bench TIMEOUT 120)
  foreach(exe bench_controller bench_hualex bench_estimator bench_gait bench_learning
              bench_dds_round_trip exo-sim)
    if(TARGET ${exe})
      add_dependencies(test_bench_smoke ${exe})
    endif()
  endforeach()
endif()
# The simulated cluster under a real systemd user manager in a private PID + mount namespace
# (systemd_cluster_test.sh says what it asserts and why a user manager). Label `systemd`; skipped
# (exit 77) where namespaces or systemd are not available; DDS domain 181; one cluster at a time
# on the machine (the lock other cluster runs take too).
if(EXO_BUILD_TESTS)
  add_test(NAME test_systemd_cluster
           COMMAND flock -o /tmp/exo-cluster.lock ${CMAKE_CURRENT_SOURCE_DIR}/systemd_cluster_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_systemd_cluster PROPERTIES
    LABELS systemd RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  exo_test_timeout(300 test_systemd_cluster)
endif()
# deploy/exo-security check notices credentials older than the roles table
# (security_check_test.sh). No DDS; openssl only.
add_test(NAME test_security_check
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security_check_test.sh ${PROJECT_SOURCE_DIR})
# 77: openssl missing (the reason is printed).
set_tests_properties(test_security_check PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
exo_test_timeout(60 test_security_check)
# cmake --install into a temporary prefix: what is installed, and that the installed units name
# the installed paths only (install_test.sh). Label `systemd`.
if(EXO_BUILD_TESTS)
  add_test(NAME test_install
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_install PROPERTIES LABELS systemd SKIP_RETURN_CODE 77)
  exo_test_timeout(300 test_install)
endif()
# The learner in its own network namespace through a Fast DDS Discovery Server
# (discovery_server_test.sh). Label `systemd`; DDS domain 182; one cluster at a time.
if(EXO_BUILD_TESTS)
  add_test(NAME test_discovery_server
           COMMAND flock -o /tmp/exo-cluster.lock ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_discovery_server PROPERTIES
    LABELS systemd RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  exo_test_timeout(300 test_discovery_server)
endif()
