#include "component_runner.hpp"

#include <pthread.h>

#include <chrono>
#include <cstdio>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "service/service_options.hpp"
#include "service/service_runtime.hpp"

namespace exo::chain {
namespace {

const char* meaning(int code) {
  switch (code) {
    case service::kExitFailure:
      return "runtime failure";
    case service::kExitConfig:
      return "bad configuration or command line";
    default:
      return "unexpected exit code";
  }
}

// argv for an entry point: {executable, args..., nullptr}, owning its strings.
class Argv {
 public:
  Argv(const std::string& program, const std::vector<std::string>& args) : strings_{program} {
    strings_.insert(strings_.end(), args.begin(), args.end());
    for (auto& s : strings_) pointers_.push_back(s.data());
    pointers_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(strings_.size()); }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> strings_;
  std::vector<char*> pointers_;
};

struct Slot {
  const ComponentSpec* spec = nullptr;
  service::Component* component = nullptr;
  std::thread thread;
  bool done = false;  // guarded by the runner's mutex
  int code = 0;
  bool reported = false;  // supervisor only
};

}  // namespace

int run_components(const std::vector<ComponentSpec>& components, service::Composition& composition,
                   spdlog::logger& log) {
  std::mutex mutex;
  std::condition_variable finished;
  std::vector<Slot> slots(components.size());
  for (std::size_t i = 0; i < components.size(); ++i) {
    slots[i].spec = &components[i];
    slots[i].component = &composition.add(components[i].label);
  }
  service::install_shutdown_handlers();

  for (auto& slot : slots) {
    slot.thread = std::thread([&slot, &mutex, &finished, &composition, &log] {
      const ComponentSpec& spec = *slot.spec;
      pthread_setname_np(pthread_self(), spec.label.substr(0, 15).c_str());
      int code = service::kExitFailure;
      {
        service::ComponentScope scope(*slot.component);
        Argv argv(spec.type->executable, spec.args);
        try {
          code = spec.type->entry(argv.argc(), argv.argv());
        } catch (const std::exception& e) {
          log.error("component {} threw: {}", spec.label, e.what());
        } catch (...) {
          log.error("component {} threw an unknown exception", spec.label);
        }
      }
      composition.finished(*slot.component);
      {
        std::lock_guard<std::mutex> lock(mutex);
        slot.done = true;
        slot.code = code;
      }
      finished.notify_all();
    });
  }

  int result = service::kExitOk;
  bool failed = false, stop_logged = false, ready_logged = false;
  std::size_t reported = 0;
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (reported < slots.size()) {
      finished.wait_for(lock, std::chrono::milliseconds(100));
      if (!ready_logged && composition.all_ready()) {
        ready_logged = true;
        std::size_t done = 0;
        for (const auto& slot : slots) done += slot.done ? 1 : 0;
        if (done == 0) {
          log.info("all {} components ready", slots.size());
        } else {
          log.info("all {} running components ready ({} finished)", slots.size() - done, done);
        }
      }
      if (!stop_logged && service::shutdown_requested()) {
        stop_logged = true;
        if (!failed) log.info("stop requested: stopping {} components", slots.size() - reported);
      }
      for (auto& slot : slots) {
        if (!slot.done || slot.reported) continue;
        slot.reported = true;
        ++reported;
        const std::string& label = slot.spec->label;
        if (slot.code == service::kExitOk) {
          if (stop_logged) {
            log.info("component {} stopped (exit 0)", label);
          } else {
            log.info("component {} finished by itself (exit 0); the others keep running", label);
          }
        } else if (!failed) {
          failed = true;
          result = slot.code;
          log.error("component {} ({}) failed with exit code {} ({}): stopping the others", label,
                    slot.spec->type->executable, slot.code, meaning(slot.code));
          stop_logged = true;
          // The other components only: their own stop flags (node.running() on any of their
          // threads sees it), so the process-wide flag stays what the signals set.
          for (auto& other : slots) other.component->request_stop();
        } else {
          log.error("component {} failed too, exit code {} ({})", label, slot.code,
                    meaning(slot.code));
        }
      }
    }
  }
  for (auto& slot : slots) slot.thread.join();
  return result;
}

int print_component_configs(const std::vector<ComponentSpec>& components) {
  for (std::size_t i = 0; i < components.size(); ++i) {
    const ComponentSpec& spec = components[i];
    std::printf("%s# component %s (%s)\n", i == 0 ? "" : "---\n", spec.label.c_str(),
                spec.type->executable.c_str());
    std::fflush(stdout);
    std::vector<std::string> args = spec.args;
    args.push_back("--print-config");
    Argv argv(spec.type->executable, args);
    const int code = spec.type->entry(argv.argc(), argv.argv());
    std::fflush(stdout);
    if (code != service::kExitOk) return code;
  }
  return service::kExitOk;
}

}  // namespace exo::chain
