# Paths use CMAKE_CURRENT_LIST_DIR so this file also works when included rather than added.
exo_test(test_monitor_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/monitor_core_test.cpp
         LIBS exo_monitor_core LABELS unit TIMEOUT 30)
exo_test(test_monitor_live_page SOURCES ${CMAKE_CURRENT_LIST_DIR}/live_page_test.cpp
         LIBS exo_monitor_core PkgConfig::CPP_HTTPLIB LABELS unit threaded TIMEOUT 30)
exo_test(test_monitor_service
         SOURCES ${CMAKE_CURRENT_LIST_DIR}/monitor_service_test.cpp
                 ${CMAKE_CURRENT_LIST_DIR}/../estimator/service_test_support.cpp
         LIBS exo_dds exo_idl nlohmann_json::nlohmann_json exo_test_child_process LABELS dds
         TIMEOUT 60)
add_dependencies(test_monitor_service exo-monitor)
target_include_directories(test_monitor_service PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../estimator)
target_compile_definitions(test_monitor_service PRIVATE
  EXO_MONITOR_EXE="$<TARGET_FILE:exo-monitor>")
# The live page in headless Chromium during a short 1-DOF demo (live_page_browser_test.sh says
# what it asserts). Label `browser`; skipped (exit 77, reason printed) where Chromium cannot start;
# DDS domain 193; one cluster at a time on the machine (the lock other cluster runs take too).
if(EXO_BUILD_TESTS)
  add_test(NAME test_monitor_live_page_browser
           COMMAND flock -o /tmp/exo-cluster.lock ${CMAKE_CURRENT_LIST_DIR}/live_page_browser_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_monitor_live_page_browser PROPERTIES
    LABELS browser RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  exo_test_timeout(300 test_monitor_live_page_browser)
endif()
