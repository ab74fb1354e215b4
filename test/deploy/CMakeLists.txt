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
