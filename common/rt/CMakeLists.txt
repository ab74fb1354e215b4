# exo_rt: hand-over between threads (header-only): Mailbox, SpscRing, BoundedQueue,
# PointerExchange. No allocation after construction, no locks on the real-time side.
add_library(exo_rt INTERFACE)
target_include_directories(exo_rt INTERFACE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(exo_rt INTERFACE Threads::Threads)

# exo_realtime: memory locking, SCHED_FIFO priority and CPU affinity of a thread, the absolute
# CLOCK_MONOTONIC sleep (realtime.hpp).
exo_library(exo_realtime SOURCES realtime.cpp LIBS exo_rt)

# exo_allocation_counter: replaces the executable's global allocation functions to count the
# allocations of marked threads (allocation_counter.hpp). Link it only into the executables that
# count (exo-controller, exo-gateway) and their tests. Sanitizer builds own the allocator: there
# the sanitizer allocator's hook counts instead.
exo_library(exo_allocation_counter SOURCES allocation_counter.cpp LIBS exo_rt)
