#pragma once
// The monitor's live page (--http ADDRESS:PORT): one HTML page, its script and style, and a JSON
// endpoint the script polls twice a second. Everything is served by the monitor itself (no CDN).
//
//   GET /             the page          GET /live.js   its script     GET /live.css  its style
//   GET /api/live     the newest snapshot (live_json below), Cache-Control: no-store
//
// Threads: cpp-httplib runs its accept loop and a small worker pool on threads of its own. The
// monitor's main thread builds a snapshot (a JSON text) every half second and hands it over with
// publish(): a string swap under a mutex, the only thing the two sides share. A request copies
// the string under the same mutex; nothing of the server ever runs on a DDS callback's path.
// The server's threads run SCHED_OTHER even when the monitor runs SCHED_FIFO (--rt on).
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "monitor_core.hpp"

namespace httplib {
class Server;
}

namespace exo::monitor {

// Where the page is served. The option's value is "PORT" (loopback, 127.0.0.1) or
// "ADDRESS:PORT" with a dotted IPv4 ADDRESS (0.0.0.0: every interface); "" means off.
struct HttpEndpoint {
  std::string address = "127.0.0.1";
  std::uint16_t port = 0;
  std::string url() const;  // http://ADDRESS:PORT/
};

// Throws std::invalid_argument with a message naming the value and what is wrong.
HttpEndpoint parse_http_endpoint(const std::string& text);

// What the page shows, at the monitor's elapsed time_s: the whole summary_json() (the same keys
// and full precision as summary.json, so the page and the file agree) plus "live": time_s,
// the recent window per joint, the gains in force, liveliness per service.
nlohmann::json live_json(const MonitorCore& core, double time_s);

// The page's assets (also used by the tests).
const std::string& live_page_html();
const std::string& live_page_script();
const std::string& live_page_style();

class LivePageServer {
 public:
  // Binds at once: throws std::runtime_error naming the endpoint when it cannot (port in use,
  // address not on this host). Serving starts on the server's own threads. Port 0: any free
  // port (tests), then endpoint() has the one bound.
  explicit LivePageServer(const HttpEndpoint& endpoint);
  ~LivePageServer();  // stops serving and joins
  LivePageServer(const LivePageServer&) = delete;
  LivePageServer& operator=(const LivePageServer&) = delete;

  void publish(std::string snapshot_json);
  std::uint64_t requests() const;
  const HttpEndpoint& endpoint() const { return endpoint_; }

 private:
  std::string snapshot() const;

  HttpEndpoint endpoint_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::string snapshot_ = "{}";
  mutable std::uint64_t requests_ = 0;  // of /api/live
};

}  // namespace exo::monitor
