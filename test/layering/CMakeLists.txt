# The dependency direction (DESIGN.md): common/ and services/ never include sim/ (or common/ a
# service), and the production executables carry no simulator code and no OpenCV.
exo_test(test_layering SOURCES layering_test.cpp LABELS unit)
foreach(program exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-sim)
  add_dependencies(test_layering ${program})
endforeach()
