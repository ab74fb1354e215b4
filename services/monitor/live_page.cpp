#include "live_page.hpp"

#include <arpa/inet.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>

#include <chrono>

#include <cmath>
#include <stdexcept>
#include <utility>

#include <httplib.h>

#include "monitor_report.hpp"

namespace exo::monitor {
namespace {

using nlohmann::json;

json number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// The service behind each topic the page judges liveliness by (the one it publishes).
const std::vector<std::pair<std::string, std::string>>& service_topics() {
  static const std::vector<std::pair<std::string, std::string>> services = {
      {"exo-sim-nodes", "sim_truth"},          {"exo-gateway", "gateway_status"},
      {"exo-estimator", "joint_state"},        {"exo-gait", "gait_phase"},
      {"exo-controller", "controller_status"}, {"exo-learner", "learner_status"}};
  return services;
}

}  // namespace

std::string HttpEndpoint::url() const {
  return "http://" + address + ":" + std::to_string(port) + "/";
}

HttpEndpoint parse_http_endpoint(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("http: '" + text + "': " + why +
                                 " (expected PORT or ADDRESS:PORT, e.g. 127.0.0.1:8080)");
  };
  HttpEndpoint endpoint;
  std::string port_text = text;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    endpoint.address = text.substr(0, colon);
    port_text = text.substr(colon + 1);
    in_addr parsed{};
    if (endpoint.address.empty() || inet_pton(AF_INET, endpoint.address.c_str(), &parsed) != 1) {
      throw bad("'" + endpoint.address + "' is not a dotted IPv4 address");
    }
  }
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos) {
    throw bad("the port must be a number 1..65535");
  }
  const unsigned long port = std::stoul(port_text);
  if (port < 1 || port > 65535) throw bad("the port must be 1..65535");
  endpoint.port = static_cast<std::uint16_t>(port);
  return endpoint;
}

json live_json(const MonitorCore& core, double time_s) {
  json live = json::object();
  live["time_s"] = time_s;
  live["final"] = false;  // true in the page published after summary.json (main.cpp)
  const auto& joints = core.joints();
  json recent_time = json::array();
  json error = json::object(), torque = json::object();
  for (const auto& joint : joints) {
    error[joint] = json::array();
    torque[joint] = json::array();
  }
  for (const auto& point : core.recent()) {
    recent_time.push_back(point.time_s);
    for (std::size_t j = 0; j < joints.size(); ++j) {
      error[joints[j]].push_back(number(point.tracking_error_rad[j]));
      torque[joints[j]].push_back(number(point.interaction_torque_nm[j]));
    }
  }
  live["recent"] = {
      {"time_s", recent_time}, {"tracking_error_rad", error}, {"interaction_torque_nm", torque}};
  json gains = json::object();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const JointGains& g = core.last_gains(j);
    gains[joints[j]] = {{"alpha", number(g.alpha)}, {"p", number(g.p)}, {"d", number(g.d)}};
  }
  live["gains"] = gains;
  json services = json::object();
  for (const auto& [service, topic] : service_topics()) {
    const double age = core.topic_age_s(topic, time_s);
    services[service] = {{"topic", topic},
                         {"age_s", number(age)},
                         {"alive", std::isfinite(age) && age <= core.config().alive_timeout_s}};
  }
  live["services"] = services;
  // The newest status interval (what changed in the last second), beside the run's totals.
  json interval = nullptr;
  if (!core.status_series().empty()) {
    const StatusPoint& p = core.status_series().back();
    interval = {{"time_s", p.time_s},
                {"controller_rate_hz", number(p.controller_rate_hz)},
                {"e2e_latency_median_us", number(p.e2e_latency_median_us)},
                {"e2e_latency_p99_us", number(p.e2e_latency_p99_us)},
                {"bus_load_percent", number(p.bus_load_percent)},
                {"cycles_without_command_percent", number(p.cycles_without_command_percent)}};
  }
  live["last_interval"] = interval;
  return {{"summary", summary_json(core, time_s)}, {"live", live}};
}

LivePageServer::LivePageServer(const HttpEndpoint& endpoint)
    : endpoint_(endpoint), server_(std::make_unique<httplib::Server>()) {
  const auto asset = [](const std::string& body, const char* type) {
    return [&body, type](const httplib::Request&, httplib::Response& response) {
      response.set_content(body, type);
    };
  };
  server_->Get("/", asset(live_page_html(), "text/html; charset=utf-8"));
  server_->Get("/index.html", asset(live_page_html(), "text/html; charset=utf-8"));
  server_->Get("/live.js", asset(live_page_script(), "text/javascript; charset=utf-8"));
  server_->Get("/live.css", asset(live_page_style(), "text/css; charset=utf-8"));
  server_->Get("/api/live", [this](const httplib::Request&, httplib::Response& response) {
    response.set_header("Cache-Control", "no-store");
    response.set_content(snapshot(), "application/json");
  });
  // Only SO_REUSEADDR: cpp-httplib's default also sets SO_REUSEPORT, with which a second monitor
  // on the same port would bind too and share the connections silently.
  server_->set_socket_options([](int socket) {
    const int yes = 1;
    ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // A stuck client must not hold a worker for long.
  server_->set_read_timeout(2, 0);
  server_->set_write_timeout(2, 0);
  // Port 0 (tests only; the option refuses it): any free port, reported by endpoint().
  const bool bound = endpoint_.port == 0
                         ? [&] {
                             const int port = server_->bind_to_any_port(endpoint_.address);
                             if (port > 0) endpoint_.port = static_cast<std::uint16_t>(port);
                             return port > 0;
                           }()
                         : server_->bind_to_port(endpoint_.address, endpoint_.port);
  if (!bound) {
    throw std::runtime_error("http: cannot listen on " + endpoint_.address + ":" +
                             std::to_string(endpoint_.port) +
                             " (port in use, or the address is not one of this host's)");
  }
  thread_ = std::thread([this] {
    // The page is no real-time work: under --rt the monitor's threads inherit SCHED_FIFO, and a
    // busy browser must not take the CPU at that priority. cpp-httplib creates its worker pool on
    // this thread, so the workers inherit SCHED_OTHER from it.
    sched_param normal{};
    normal.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    server_->listen_after_bind();
  });
  // stop() only ends a loop that is running: wait for it, so the destructor cannot miss it.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!server_->is_running() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server_->is_running()) {
    server_->stop();
    thread_.join();
    throw std::runtime_error("http: the server on " + endpoint_.address + ":" +
                             std::to_string(endpoint_.port) + " did not start");
  }
}

LivePageServer::~LivePageServer() {
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

void LivePageServer::publish(std::string snapshot_json) {
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_.swap(snapshot_json);  // the old text is freed outside the lock (snapshot_json)
}

std::string LivePageServer::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_;
  return snapshot_;
}

std::uint64_t LivePageServer::requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_;
}

}  // namespace exo::monitor
