# Fault tests (label fault): the services as real processes on private DDS domains 170-179 (the
# fault tests' own range), the test playing the missing peers over DDS. Run them alone on a shared
# machine (RUN_SERIAL; wrap the ctest call in `flock /tmp/exo-cluster.lock` there).
add_library(exo_fault_test_support STATIC fault_process.cpp bus_recorder.cpp)
target_link_libraries(exo_fault_test_support PUBLIC exo_dds exo_idl exo_can Threads::Threads
                      PRIVATE exo_test_child_process exo_realtime)
target_compile_options(exo_fault_test_support PRIVATE ${EXO_WARNING_FLAGS})
target_compile_definitions(exo_fault_test_support PRIVATE
  EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EXO_BINARY_DIR="${PROJECT_BINARY_DIR}")

# The learner's atomic checkpoint write, directly (a forked writer SIGKILLed mid-write).
exo_test(test_learner_checkpoint_file SOURCES checkpoint_file_test.cpp LIBS exo_learner_core
         LABELS unit fault TIMEOUT 60)

# exo-controller: watchdog (zero torque + disable), rejected snapshots, restart + transient-local,
# exit code 2 (domains 170-173); the safety supervisor with a real estimator or gait classifier
# SIGKILLed and restarted (domains 195-196).
exo_test(test_controller_process SOURCES controller_process_test.cpp
         LIBS exo_fault_test_support exo_learning exo_estimation LABELS fault TIMEOUT 240 RUN_SERIAL)
add_dependencies(test_controller_process exo-controller exo-estimator exo-gait)
target_compile_definitions(test_controller_process PRIVATE EXO_CONTROLLER_EXE="$<TARGET_FILE:exo-controller>"
  EXO_ESTIMATOR_EXE="$<TARGET_FILE:exo-estimator>" EXO_GAIT_EXE="$<TARGET_FILE:exo-gait>")

# exo-learner: --checkpoint resume, --fresh, a crash mid-write, SIGKILL while checkpointing, exit
# code 2, a checkpoint of another state size (exit 2). Domains 174-176 and 232.
exo_test(test_learner_process SOURCES learner_process_test.cpp
         LIBS exo_fault_test_support exo_learner_core LABELS fault TIMEOUT 240 RUN_SERIAL)
add_dependencies(test_learner_process exo-learner)
target_compile_definitions(test_learner_process PRIVATE EXO_LEARNER_EXE="$<TARGET_FILE:exo-learner>")

# A hostile (buggy or compromised, authenticated) DDS peer against a real exo-controller: bad joint
# states, gait phases and policy snapshots rejected, counted, logged, never commanded; the command
# limits and the small-gain fallback through the process; per-joint limits; bad transitions to a
# real exo-learner. Domains 205-209.
exo_test(test_hostile_dds SOURCES hostile_dds_test.cpp
         LIBS exo_fault_test_support exo_learning exo_controller LABELS fault TIMEOUT 240 RUN_SERIAL)
add_dependencies(test_hostile_dds exo-controller exo-learner)
target_compile_definitions(test_hostile_dds PRIVATE EXO_CONTROLLER_EXE="$<TARGET_FILE:exo-controller>"
  EXO_LEARNER_EXE="$<TARGET_FILE:exo-learner>" EXO_BINARY_DIR="${PROJECT_BINARY_DIR}")
# CAN faults: exo-sim-nodes and exo-gateway on two udp CAN groups with exo-can-fault between
# them, one fault per case (drops 1/10/50 %, corrupt, wrong DLC, unknown ids, duplicates,
# reorder, stale counters, delay, a silent node, a flood; one id's frames dropped, with exo-gait on
# the gateway's sensor_frame), the test as the controller and as a listener on both groups.
# Domains 200-204 and 212.
if(TARGET exo-gateway AND TARGET exo-sim-nodes AND TARGET exo-can-fault AND TARGET exo-gait)
  exo_test(test_can_fault_process SOURCES can_fault_process_test.cpp
           LIBS exo_fault_test_support exo_test_child_process exo_can LABELS fault TIMEOUT 240 RUN_SERIAL)
  add_dependencies(test_can_fault_process exo-gateway exo-sim-nodes exo-can-fault exo-gait
                   exo_security_credentials)
  target_compile_definitions(test_can_fault_process PRIVATE EXO_GATEWAY_EXE="$<TARGET_FILE:exo-gateway>"
    EXO_SIM_NODES_EXE="$<TARGET_FILE:exo-sim-nodes>" EXO_CAN_FAULT_EXE="$<TARGET_FILE:exo-can-fault>"
    EXO_GAIT_EXE="$<TARGET_FILE:exo-gait>")
endif()
# The command path through exo-gateway and exo-sim-nodes (HUALEX, one udp CAN group), the test as
# the controller and a listener on the bus: hostile joint_command messages never become an
# enabled torque frame (frame by frame; finite torques beyond the plant's limit included), counted in
# gateway_status and logged; the nodes' own
# 20 ms command watchdog with the gateway SIGSTOPped, and recovery. Domains 210-211.
if(TARGET exo-gateway AND TARGET exo-sim-nodes)
  exo_test(test_hostile_gateway SOURCES hostile_gateway_test.cpp
           LIBS exo_fault_test_support exo_can exo_hualex LABELS fault TIMEOUT 120 RUN_SERIAL)
  add_dependencies(test_hostile_gateway exo-gateway exo-sim-nodes exo_security_credentials)
  target_compile_definitions(test_hostile_gateway PRIVATE EXO_GATEWAY_EXE="$<TARGET_FILE:exo-gateway>"
    EXO_SIM_NODES_EXE="$<TARGET_FILE:exo-sim-nodes>" EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# Hostile sensor_frame messages (the test as the gateway) to a real exo-estimator and exo-gait:
# nothing non-finite or derived from the bad input on joint_state / gait_phase; rejections
# counted and logged. Domain 213.
exo_test(test_hostile_sensor_frame SOURCES hostile_sensor_frame_test.cpp
         LIBS exo_fault_test_support exo_estimation LABELS fault TIMEOUT 120 RUN_SERIAL)
add_dependencies(test_hostile_sensor_frame exo-estimator exo-gait exo_security_credentials)
target_compile_definitions(test_hostile_sensor_frame PRIVATE EXO_ESTIMATOR_EXE="$<TARGET_FILE:exo-estimator>"
  EXO_GAIT_EXE="$<TARGET_FILE:exo-gait>")
# Machine stalls in a HUALEX real-time chain of real processes (sim-nodes, gateway, estimator,
# gait, controller; the test as observer): the gateway and the estimator SIGSTOPped for 40 ms,
# five times each; and the test as the gateway with three gaps after which the estimator's
# extrapolation is 0.48 rad off (the stall fault, deterministic). No safety fault may latch and
# commands continue. Domain 214.
if(TARGET exo-gateway AND TARGET exo-sim-nodes)
  exo_test(test_stall_process SOURCES stall_process_test.cpp
           LIBS exo_fault_test_support exo_estimation LABELS fault TIMEOUT 180 RUN_SERIAL)
  add_dependencies(test_stall_process exo-gateway exo-sim-nodes exo-estimator exo-gait exo-controller
                   exo_security_credentials)
  target_compile_definitions(test_stall_process PRIVATE EXO_GATEWAY_EXE="$<TARGET_FILE:exo-gateway>"
    EXO_SIM_NODES_EXE="$<TARGET_FILE:exo-sim-nodes>" EXO_ESTIMATOR_EXE="$<TARGET_FILE:exo-estimator>"
    EXO_GAIT_EXE="$<TARGET_FILE:exo-gait>" EXO_CONTROLLER_EXE="$<TARGET_FILE:exo-controller>")
endif()
