cmake_minimum_required(VERSION 3.22)
project(hualex_control_stack VERSION 0.1.0 LANGUAGES CXX)

# One build for the whole control stack: libraries in common/, services, the simulator, tests.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(EXO_BUILD_TESTS "Build the unit, integration and fault tests" ON)
option(EXO_BUILD_BENCHMARKS "Build the benchmarks" ON)
# Sanitizer trees (run by `deploy/exo test` after the main tree, README "Sanitizers"):
# -DEXO_SANITIZE=address instruments every target with ASan + UBSan (undefined behaviour is an
# error, not a warning), -DEXO_SANITIZE=thread with TSan; compile and link.
set(EXO_SANITIZE "" CACHE STRING "Sanitizers for every target: empty, address (ASan+UBSan) or thread (TSan)")
set_property(CACHE EXO_SANITIZE PROPERTY STRINGS "" address thread)
if(EXO_SANITIZE)
  if(NOT EXO_SANITIZE MATCHES "^(address|thread)$")
    message(FATAL_ERROR "EXO_SANITIZE must be empty, address or thread (got '${EXO_SANITIZE}')")
  endif()
  if(EXO_SANITIZE STREQUAL "address")
    set(EXO_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  else()
    set(EXO_SANITIZER_FLAGS -fsanitize=thread)
  endif()
  add_compile_options(${EXO_SANITIZER_FLAGS} -fno-omit-frame-pointer)
  # The code that must differ there (no mlockall: common/rt/realtime.cpp) tests this.
  add_compile_definitions(EXO_SANITIZER_BUILD)
  add_link_options(${EXO_SANITIZER_FLAGS})
  # The same tests run several times slower here (measured: ASan+UBSan about 3 x on number
  # crunching at -O1, more while processes start; test_experiments_table_b1 took 784 s on two
  # loaded cores, 2.6 x the plain tree's 300 s timeout, 2026-12-23): every test's TIMEOUT is 4 x
  # the plain tree's, and the tests' waits for something to happen scale with it
  # (exo_test_timeout(), test/support/exo_ctest.cmake). What the tests assert does not change.
  set(EXO_TEST_TIME_SCALE 4)
endif()

# Fuzz trees (test/fuzz, run by the fuzz smoke test): -DEXO_BUILD_FUZZERS=ON with clang
# instruments every target for libFuzzer with ASan+UBSan and adds the fuzz_* targets; build only
# those (test/fuzz/run_fuzzers builds such a tree in <build>/fuzz).
option(EXO_BUILD_FUZZERS "libFuzzer targets with ASan+UBSan (clang only)" OFF)
if(EXO_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EXO_BUILD_FUZZERS needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings apply to our own code only (generated IDL code gets its own, quieter flags).
set(EXO_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# The monitor's live page (--http): Debian's cpp-httplib 0.11 is a shared library with a pkg-config
# file (libcpp-httplib-dev), not the upstream single header.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# OpenCV: only core, imgproc and imgcodecs are installed (the full -dev package is ~640 MiB);
# those ship no CMake config, so import them by hand.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  add_library(opencv::${module} UNKNOWN IMPORTED)
  set_target_properties(opencv::${module} PROPERTIES
    IMPORTED_LOCATION "${OPENCV_${module}_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OPENCV_INCLUDE_DIR}")
endforeach()

find_program(FASTDDSGEN fastddsgen REQUIRED)

# exo_library(NAME SOURCES... [LIBS ...]): a static library of the folder it is declared in,
# whose headers are included as "<folder>/<header>.hpp" (e.g. "control/multi_controller.hpp").
# Each library exports only its own folder: <build>/include/<NAME>/<folder> is a link to it, and
# that directory is the library's public include path. So a file sees the headers of exactly the
# libraries it links (DESIGN.md, "Dependency direction"): a service that does not link the
# simulator cannot include a sim/ header, and a common/ library that includes another area's
# header must link that library.
function(exo_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(root ${PROJECT_BINARY_DIR}/include/${name})
  file(MAKE_DIRECTORY ${root})
  file(REMOVE ${root}/${folder})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${root}/${folder} SYMBOLIC)
  target_include_directories(${name} PUBLIC ${root})
  target_compile_options(${name} PRIVATE ${EXO_WARNING_FLAGS})
  target_link_libraries(${name} PUBLIC ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# exo_executable(NAME SOURCES... [LIBS ...]): an installed program.
function(exo_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${EXO_WARNING_FLAGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  # All programs land in <build>/bin, like an installed tree: the entry script, the systemd
  # units generated for the build tree and the tests find them there.
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()

# Every folder below common/, services/, sim/ and test/ with a CMakeLists.txt is one unit.
function(exo_add_children dir)
  file(GLOB children LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/${dir}/*")
  list(SORT children)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()

add_subdirectory(idl)
exo_add_children(common)
add_subdirectory(sim)
exo_add_children(services)

if(EXO_BUILD_TESTS OR EXO_BUILD_BENCHMARKS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(${PROJECT_SOURCE_DIR}/test/support/exo_ctest.cmake)
  # The main() of every test binary: GoogleTest's, plus exit EXO_TEST_SKIP_CODE when a case
  # skipped and none failed, so CTest reports skips as skipped (test/support/gtest_main.cpp).
  add_library(exo_gtest_main STATIC ${PROJECT_SOURCE_DIR}/test/support/gtest_main.cpp)
  target_compile_options(exo_gtest_main PRIVATE ${EXO_WARNING_FLAGS})
  target_compile_definitions(exo_gtest_main PRIVATE EXO_TEST_SKIP_CODE=${EXO_TEST_SKIP_CODE})
  target_link_libraries(exo_gtest_main PUBLIC GTest::gtest)
  # exo_test(NAME SOURCES... [LIBS ...] [LABELS ...] [TIMEOUT S] [RUN_SERIAL] [SKIPPABLE CASE...]):
  # one GoogleTest binary registered with CTest (exo_register_gtest: a skipped case shows as
  # skipped; SKIPPABLE cases, those that skip where a tool or privilege is missing, are CTest
  # tests of their own). Properties set later go through exo_test_properties(NAME ...).
  function(exo_test name)
    cmake_parse_arguments(ARG "RUN_SERIAL" "TIMEOUT" "SOURCES;LIBS;LABELS;SKIPPABLE" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_compile_options(${name} PRIVATE ${EXO_WARNING_FLAGS})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} exo_gtest_main GTest::gtest)
    # Shared test helpers: #include "support/allocation_counter.hpp" (its .cpp replaces the global
    # allocation functions, so it is compiled into the test binaries that list it).
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
    target_compile_definitions(${name} PRIVATE
      EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EXO_BINARY_DIR="${PROJECT_BINARY_DIR}")
    exo_register_gtest(${name} COMMAND ${name} SKIPPABLE ${ARG_SKIPPABLE})
    if(NOT ARG_LABELS)
      set(ARG_LABELS unit)
    endif()
    if(NOT ARG_TIMEOUT)
      set(ARG_TIMEOUT 300)
    endif()
    get_property(ctest_names GLOBAL PROPERTY EXO_CTEST_NAMES_${name})
    set_tests_properties(${ctest_names} PROPERTIES LABELS "${ARG_LABELS}")
    exo_test_timeout(${ARG_TIMEOUT} ${ctest_names})
    if(ARG_RUN_SERIAL)
      set_tests_properties(${ctest_names} PROPERTIES RUN_SERIAL TRUE)
    endif()
    # Label threaded: several of our threads share memory in the test's process; the TSan tree
    # builds only these (target exo_threaded_tests) and runs ctest -L threaded.
    if("threaded" IN_LIST ARG_LABELS)
      set_property(GLOBAL APPEND PROPERTY EXO_THREADED_TEST_TARGETS ${name})
    endif()
  endfunction()
  # The tests' allocation counter: replaced allocation functions, or in sanitizer trees (whose
  # runtime owns malloc) the sanitizer allocator's hook.
  if(EXO_SANITIZE)
    set(EXO_ALLOCATION_COUNTER ${PROJECT_SOURCE_DIR}/test/support/allocation_counter_sanitizer.cpp)
  else()
    set(EXO_ALLOCATION_COUNTER ${PROJECT_SOURCE_DIR}/test/support/allocation_counter.cpp)
  endif()
  # exo_benchmark(NAME SOURCES... [LIBS ...]): a benchmark program (Google Benchmark ones list
  # benchmark::benchmark), next to the tests of what it measures in the source tree and in
  # <build>/bench in the build tree, where `deploy/exo bench` runs it. Timings are reported, never
  # asserted. Nothing is built with -DEXO_BUILD_BENCHMARKS=OFF.
  if(EXO_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
  function(exo_benchmark name)
    if(NOT EXO_BUILD_BENCHMARKS)
      return()
    endif()
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_compile_options(${name} PRIVATE ${EXO_WARNING_FLAGS})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS})
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  endfunction()
  exo_add_children(test)
  get_property(threaded_tests GLOBAL PROPERTY EXO_THREADED_TEST_TARGETS)
  add_custom_target(exo_threaded_tests DEPENDS ${threaded_tests})
  # The node runtime's tests start secured participants: the build tree's credentials (below).
  add_dependencies(exo_threaded_tests exo_security_credentials)
endif()

# systemd units: one set generated for the build tree (tests, a user manager), one for the
# installed tree. Templates: deploy/systemd/*.in.
include(GNUInstallDirs)
file(GLOB EXO_UNIT_TEMPLATES ${PROJECT_SOURCE_DIR}/deploy/systemd/*.in)
foreach(template ${EXO_UNIT_TEMPLATES})
  get_filename_component(unit ${template} NAME_WLE)
  set(EXO_BINDIR ${PROJECT_BINARY_DIR}/bin)
  set(EXO_CONFDIR ${PROJECT_BINARY_DIR}/etc)
  set(EXO_DOCDIR ${PROJECT_SOURCE_DIR})
  set(EXO_SECDIR ${PROJECT_BINARY_DIR}/security)
  configure_file(${template} ${PROJECT_BINARY_DIR}/systemd/${unit} @ONLY)
endforeach()
# The build tree's etc/: the default configs and the QoS file, as installed.
file(COPY ${PROJECT_SOURCE_DIR}/deploy/config/ DESTINATION ${PROJECT_BINARY_DIR}/etc)
file(COPY ${PROJECT_SOURCE_DIR}/deploy/qos/exo_qos.xml DESTINATION ${PROJECT_BINARY_DIR}/etc/qos)

# DDS-Security credentials of the build tree (a local test CA and one identity per role of
# deploy/security/roles): the services, the demo and the tests are secure by default and find
# them in <build>/security. Made anew when the roles or the governance change. Never installed:
# a real system makes its own (README, "Security").
find_program(EXO_OPENSSL openssl REQUIRED)
add_custom_command(
  OUTPUT ${PROJECT_BINARY_DIR}/security/ca.pem
  COMMAND ${PROJECT_SOURCE_DIR}/deploy/exo-security init --force --dir ${PROJECT_BINARY_DIR}/security
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/exo-security ${PROJECT_SOURCE_DIR}/deploy/security/roles
          ${PROJECT_SOURCE_DIR}/deploy/security/governance.xml
  COMMENT "DDS-Security: test CA and identities in ${PROJECT_BINARY_DIR}/security"
  VERBATIM)
add_custom_target(exo_security_credentials ALL DEPENDS ${PROJECT_BINARY_DIR}/security/ca.pem)

# Everything lands below the prefix: <prefix>/bin, <prefix>/etc/hualex (configs, QoS, hualex.env),
# <prefix>/share/hualex (URDF, gait data, DBC, QoS, scripts), <prefix>/lib/systemd/system (units;
# systemd reads /usr/local/lib/systemd/system and /usr/lib/systemd/system). The installed units
# are generated at install time, so they name the prefix `cmake --install --prefix P` was given,
# not the configured one.
# The configuration in <prefix>/etc/hualex is the operator's: installed where absent, never
# overwritten by a later install (the shipped defaults are always in <prefix>/share/hualex/config).
install(DIRECTORY deploy/config/ DESTINATION share/hualex/config)
file(GLOB EXO_CONFIG_FILES ${PROJECT_SOURCE_DIR}/deploy/config/*)
install(CODE "
  set(confdir \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}/hualex\")
  foreach(file ${EXO_CONFIG_FILES} ${PROJECT_SOURCE_DIR}/deploy/qos/exo_qos.xml)
    get_filename_component(name \"\${file}\" NAME)
    set(dir \"\${confdir}\")
    if(name STREQUAL exo_qos.xml)
      set(dir \"\${confdir}/qos\")
    endif()
    if(EXISTS \"\${dir}/\${name}\")
      message(STATUS \"Kept (the operator's): \${dir}/\${name}\")
    else()
      file(INSTALL \"\${file}\" DESTINATION \"\${dir}\")
    endif()
  endforeach()
")
install(DIRECTORY deploy/models deploy/data deploy/can deploy/qos DESTINATION share/hualex)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/hualex)
install(PROGRAMS deploy/exo deploy/exo-demo deploy/exo-bench deploy/exo-netns deploy/exo-security
        DESTINATION share/hualex)
install(DIRECTORY deploy/security DESTINATION share/hualex)
install(CODE "
  set(EXO_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(EXO_CONFDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}/hualex\")
  set(EXO_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/doc/hualex\")
  set(EXO_SECDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}/hualex/security\")
  foreach(template ${EXO_UNIT_TEMPLATES})
    get_filename_component(unit \"\${template}\" NAME_WLE)
    set(target \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/\${unit}\")
    message(STATUS \"Installing: \${target}\")
    configure_file(\"\${template}\" \"\${target}\" @ONLY)
  endforeach()
")
