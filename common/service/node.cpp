#include "service/node.hpp"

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
    dds_ = std::make_unique<dds::DdsContext>(common_.dds_config(name_));
    dds_->discovery().set_security_event_sink(
        [log = log_](const std::string& event) { log->warn("{}", event); });
  }
  return *dds_;
}

}  // namespace exo::service
