#pragma once

// Private DDS domains and topic prefixes for tests, so concurrent test runs on one host (and a
// running cluster on domain 0) never see each other's data.

#include <cstdint>
#include <string>

#include "dds/context.hpp"

namespace exo::dds::test {

// The repository's QoS file.
std::string qos_file();

// Domain id = base + (hash(suite) % 60), base 100 unless EXO_TEST_DOMAIN_BASE is set. Ids in
// 100..159 stay clear of the cluster's default 0, of small ids people pick by hand and of the
// fixed domains of the cluster, fault and deploy tests (160..232).
std::uint32_t test_domain_id(const std::string& suite);

// "test<pid>_<suite>": topics of one process never meet another's, even on a shared domain.
std::string test_topic_prefix(const std::string& suite);

// A context on the suite's domain with the exo_localhost profile.
DdsContextConfig test_context_config(const std::string& suite, const std::string& name);

}  // namespace exo::dds::test
