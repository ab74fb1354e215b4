// The live page without a cluster: the --http value's parsing, the JSON the page polls (the
// summary.json keys plus the live window) and the server on loopback, read with an HTTP client.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "live_page.hpp"
#include "monitor_core.hpp"
#include "monitor_report.hpp"

namespace exo::monitor {
namespace {

TEST(HttpEndpoint, PortAloneIsLoopbackAndAnAddressIsKept) {
  const HttpEndpoint port_only = parse_http_endpoint("8080");
  EXPECT_EQ(port_only.address, "127.0.0.1");
  EXPECT_EQ(port_only.port, 8080);
  EXPECT_EQ(port_only.url(), "http://127.0.0.1:8080/");
  const HttpEndpoint any = parse_http_endpoint("0.0.0.0:65535");
  EXPECT_EQ(any.address, "0.0.0.0");
  EXPECT_EQ(any.port, 65535);
}

TEST(HttpEndpoint, BadValuesAreRefusedWithTheReason) {
  const auto reason = [](const std::string& text) {
    try {
      parse_http_endpoint(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  for (const char* text : {"", "abc", "0", "70000", "123456", "127.0.0.1:", "8080 "}) {
    EXPECT_NE(reason(text).find("the port must be"), std::string::npos)
        << text << ": " << reason(text);
  }
  for (const char* text : {"localhost:8080", "1.2.3:80", ":80", "[::1]:80", "256.0.0.1:80"}) {
    EXPECT_NE(reason(text).find("is not a dotted IPv4 address"), std::string::npos)
        << text << ": " << reason(text);
  }
  EXPECT_NE(reason("x:1").find("expected PORT or ADDRESS:PORT"), std::string::npos);
}

MonitorCore small_run() {
  MonitorConfig config;
  config.joint_count = 1;
  MonitorCore core(config);
  for (std::uint64_t k = 0; k < 300; ++k) {
    SimTruthSample s;
    s.joint_count = 1;
    s.sample_index = k;
    s.pilot_position_rad[0] = 0.5 * std::sin(0.01 * static_cast<double>(k));
    s.exo_position_rad[0] = s.pilot_position_rad[0] - 0.01;
    s.interaction_torque_nm[0] = 0.25;
    core.add_sim_truth(s);
    JointCommandSample c;
    c.joint_count = 1;
    c.sample_index = k;
    c.gains[0] = {2.5, 40.0, 1.5};
    core.add_joint_command(c);
  }
  core.set_topic_counters("sim_truth", {300, 0, 0, 0}, 10.0);
  core.set_topic_counters("controller_status", {3, 0, 0, 0}, 5.0);
  return core;
}

TEST(LiveJson, CarriesTheSummaryAndTheLiveWindow) {
  const MonitorCore core = small_run();
  const nlohmann::json j = live_json(core, 10.5);
  EXPECT_EQ(j["summary"], summary_json(core, 10.5));  // same keys, same numbers as summary.json
  const auto& live = j["live"];
  EXPECT_DOUBLE_EQ(live["time_s"].get<double>(), 10.5);
  ASSERT_EQ(live["recent"]["time_s"].size(), 30U);  // decimated rows at 100 Hz
  EXPECT_NEAR(live["recent"]["tracking_error_rad"]["rig_joint"][0].get<double>(), 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(live["recent"]["interaction_torque_nm"]["rig_joint"][29].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(live["gains"]["rig_joint"]["alpha"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(live["gains"]["rig_joint"]["p"].get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(live["gains"]["rig_joint"]["d"].get<double>(), 1.5);
  // Live: heard 0.5 s ago; silent: 5.5 s ago (timeout 2.5 s); never heard: null age.
  EXPECT_TRUE(live["services"]["exo-sim-nodes"]["alive"].get<bool>());
  EXPECT_DOUBLE_EQ(live["services"]["exo-sim-nodes"]["age_s"].get<double>(), 0.5);
  EXPECT_FALSE(live["services"]["exo-controller"]["alive"].get<bool>());
  EXPECT_FALSE(live["services"]["exo-learner"]["alive"].get<bool>());
  EXPECT_TRUE(live["services"]["exo-learner"]["age_s"].is_null());
  EXPECT_EQ(live["services"].size(), 6U);
  EXPECT_TRUE(live["last_interval"].is_null());  // no status point yet
}

TEST(LivePageServer, ServesThePageItsAssetsAndTheNewestSnapshot) {
  LivePageServer server(HttpEndpoint{"127.0.0.1", 0});
  ASSERT_GT(server.endpoint().port, 0);
  httplib::Client client("127.0.0.1", server.endpoint().port);
  client.set_connection_timeout(2, 0);

  const auto page = client.Get("/");
  ASSERT_TRUE(page) << httplib::to_string(page.error());
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(page->body.find("<script src=\"/live.js\"></script>"), std::string::npos);
  EXPECT_EQ(page->body.find("http"), std::string::npos);  // no URL elsewhere (no CDN)
  const auto script = client.Get("/live.js");
  ASSERT_TRUE(script);
  EXPECT_NE(script->body.find("fetch('/api/live'"), std::string::npos);
  EXPECT_NE(script->body.find("PERIOD_MS = 500"), std::string::npos);  // >= 1 update per second
  ASSERT_TRUE(client.Get("/live.css"));
  EXPECT_EQ(client.Get("/nothing")->status, 404);

  const auto empty = client.Get("/api/live");
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->body, "{}");
  EXPECT_EQ(empty->get_header_value("Cache-Control"), "no-store");
  server.publish(R"({"live":{"time_s":1.5}})");
  EXPECT_EQ(client.Get("/api/live")->body, R"({"live":{"time_s":1.5}})");
  server.publish(R"({"live":{"time_s":2.0}})");
  EXPECT_EQ(client.Get("/api/live")->body, R"({"live":{"time_s":2.0}})");
  EXPECT_EQ(server.requests(), 3U);

  // The same port again: refused with the endpoint named.
  try {
    LivePageServer second(server.endpoint());
    ADD_FAILURE() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" +
                                         std::to_string(server.endpoint().port)),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace exo::monitor
