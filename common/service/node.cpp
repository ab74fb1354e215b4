#include "service/node.hpp"

#include <stdexcept>

namespace exo::service {

Node::Node(const ServiceOptions& options, std::shared_ptr<spdlog::logger> log,
           RealtimeState realtime)
    : name_(options.service_name()),
      component_(current_component()),
      common_(options.common()),
      realtime_(std::move(realtime)),
      log_(std::move(log)),
      notifier_(options.common().notify_systemd) {}

Node::~Node() = default;

dds::DdsContext& Node::dds() {
  if (!dds_) {
    // The participant's own threads (the transports' receive threads and the event thread:
    // discovery, DDS-Security handshakes, heartbeats and acknowledgements; none is on the 1 kHz
    // data path, which is data-sharing or intra-process) are created with the participant and
    // inherit the creating thread's scheduling. They run SCHED_OTHER: the security handshakes
    // take OpenSSL 3's process-wide locks, and two of these threads at SCHED_FIFO waiting for
    // such a lock that a lower-priority thread held kept both CPUs busy for good (exo-chain, 2
    // of 15 composed demos on this 2-core machine: no frame went through and the container
    // could not stop). The calling thread returns to its real-time scheduling right after, so
    // the readers created next get their data-sharing listener threads at SCHED_FIFO.
    const bool fifo = realtime_.fifo;
    if (fifo) rt::make_thread_normal();
    try {
      dds_ = std::make_unique<dds::DdsContext>(common_.dds_config(name_));
    } catch (...) {
      // The participant's error is the one to report (a DdsError is exit 2); the thread is
      // leaving anyway.
      if (fifo) {
        try {
          restore_realtime();
        } catch (const std::runtime_error&) {
        }
      }
      throw;
    }
    if (fifo) restore_realtime();
    dds_->discovery().set_security_event_sink(
        [log = log_](const std::string& event) { log->warn("{}", event); });
  }
  return *dds_;
}

void Node::restore_realtime() {
  const rt::RtResult fifo = rt::set_thread_fifo(realtime_.priority);
  rt::RtResult pinned;
  pinned.applied = true;
  if (!realtime_.cpus.empty()) pinned = rt::set_thread_affinity(realtime_.cpus);
  // It ran with both a moment ago: a refusal now is not a configuration the user chose.
  if (!fifo || !pinned) {
    throw std::runtime_error("real-time scheduling could not be restored after the DDS "
                             "participant was created: " +
                             (!fifo ? fifo.describe() : pinned.describe()));
  }
}

}  // namespace exo::service
