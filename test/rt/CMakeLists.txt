# The real-time hand-over library (common/rt). Label rt: run them under the sanitizers with
#   cmake -B build-tsan -DEXO_SANITIZE=thread ... && cmake --build build-tsan --target <these>
#   ctest --test-dir build-tsan -L rt
exo_test(test_rt_spsc_ring SOURCES spsc_ring_test.cpp LIBS exo_rt LABELS unit rt threaded TIMEOUT 120)
exo_test(test_rt_mailbox SOURCES mailbox_test.cpp LIBS exo_rt LABELS unit rt threaded TIMEOUT 120)
exo_test(test_rt_bounded_queue SOURCES bounded_queue_test.cpp LIBS exo_rt LABELS unit rt threaded TIMEOUT 120)
exo_test(test_rt_pointer_exchange SOURCES pointer_exchange_test.cpp LIBS exo_rt LABELS unit rt threaded
         TIMEOUT 300)
exo_test(test_rt_policy_exchange SOURCES policy_exchange_test.cpp LIBS exo_rt exo_learning
         LABELS unit rt threaded TIMEOUT 300)
# The tests' allocation counter (in sanitizer trees the sanitizer allocator's hook).
exo_test(test_rt_allocation SOURCES allocation_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_rt
         LABELS unit rt TIMEOUT 60)
# The services' counter (exo_allocation_counter) replaces malloc/operator new: this test's exact
# counts are those replaced functions'. In sanitizer trees, whose allocators own malloc, the counter
# counts through the allocator's hook instead (a realloc there is an allocation and a free), so
# this test runs in plain builds only; there the services' counting is checked by test_cluster.
if(NOT EXO_SANITIZE)
  exo_test(test_rt_allocation_counter SOURCES allocation_counter_test.cpp
           LIBS exo_allocation_counter LABELS unit rt TIMEOUT 60)
endif()
exo_test(test_rt_sample_index_ring SOURCES sample_index_ring_test.cpp LIBS exo_rt LABELS unit rt threaded
         TIMEOUT 120)
# Real-time set-up (exo_realtime): what needs no privilege, and what needs one (SCHED_FIFO,
# affinity, mlockall). The privileged tests GTEST_SKIP with the reason where the system refuses;
# CTest then reports the test as skipped, not passed (exit 77, test/support/gtest_main.cpp).
exo_test(test_rt_realtime SOURCES realtime_test.cpp LIBS exo_realtime LABELS unit rt TIMEOUT 60)
exo_test(test_rt_realtime_privileged SOURCES realtime_privileged_test.cpp LIBS exo_realtime
         LABELS unit rt TIMEOUT 60)
