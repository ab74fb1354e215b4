# exo_rt: hand-over between threads (header-only): Mailbox, SpscRing, BoundedQueue,
# PointerExchange. No allocation after construction, no locks on the real-time side.
add_library(exo_rt INTERFACE)
target_include_directories(exo_rt INTERFACE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(exo_rt INTERFACE Threads::Threads)
