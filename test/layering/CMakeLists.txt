# The dependency direction (DESIGN.md): common/ and services/ never include sim/ (or common/ a
# service), and the production executables carry no simulator code and no OpenCV.
exo_test(test_layering SOURCES layering_test.cpp LABELS unit)
foreach(program exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-chain exo-sim)
  add_dependencies(test_layering ${program})
endforeach()

# "A service that includes a sim/ header does not compile": two probes with the controller
# service's libraries, built on demand by the tests: the common/ include compiles, the sim/ one
# fails because the header is not on the include path.
foreach(probe sim_include_probe common_include_probe)
  add_executable(exo_${probe} EXCLUDE_FROM_ALL ${probe}.cpp)
  target_link_libraries(exo_${probe} PRIVATE exo_controller exo_controller_shell exo_service exo_rt exo_dds exo_idl)
endforeach()
add_test(NAME test_layering_common_header_is_visible
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target exo_common_include_probe)
add_test(NAME test_layering_sim_header_is_invisible
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target exo_sim_include_probe)
# Two builds in one tree must not run at once.
set_tests_properties(test_layering_common_header_is_visible PROPERTIES LABELS unit RESOURCE_LOCK build_tree)
set_tests_properties(test_layering_sim_header_is_invisible PROPERTIES LABELS unit RESOURCE_LOCK build_tree
  PASS_REGULAR_EXPRESSION "hualex_simulation.hpp.*(No such file or directory|file not found)")
exo_test_timeout(300 test_layering_common_header_is_visible test_layering_sim_header_is_invisible)
