#pragma once
// Runs components on threads of one process and supervises them (exo-chain).
#include <spdlog/logger.h>

#include <vector>

#include "chain_arguments.hpp"
#include "service/composition.hpp"

namespace exo::chain {

// Starts every component on its own thread (named after its label) as a Component of
// `composition`, with argv = {executable, args...}, then waits until all have returned.
//  - SIGINT/SIGTERM (the process-wide stop) stops them all; each returns 0.
//  - A component that returns non-zero (or throws: 1) stops the others (Component::request_stop)
//    and is logged by name; the result is its exit code (the first failure's, if several fail).
//  - A component that returns 0 by itself is logged; the others keep running.
// Returns 0 when every component returned 0.
int run_components(const std::vector<ComponentSpec>& components, service::Composition& composition,
                   spdlog::logger& log);

// exo-chain --print-config: each component's own --print-config on stdout, in order, one YAML
// document per component headed "# component <label> (<executable>)"; nothing starts. Returns 0,
// or the first component's non-zero exit code (its bad option, on stderr).
int print_component_configs(const std::vector<ComponentSpec>& components);

}  // namespace exo::chain
