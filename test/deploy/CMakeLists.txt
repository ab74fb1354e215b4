exo_test(test_systemd_units SOURCES systemd_units_test.cpp LABELS unit)
exo_test(test_deploy_files SOURCES deploy_files_test.cpp LIBS yaml-cpp LABELS unit)
# The units and configs name the executables: build them first.
foreach(exe exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor exo-sim-nodes exo-chain)
  if(TARGET ${exe})
    add_dependencies(test_systemd_units ${exe})
    add_dependencies(test_deploy_files ${exe})
  endif()
endforeach()
