#include "tests/support/domains.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <optional>

#include "tools/launcher.hpp"

namespace pursuit::testing {

int lease_domain() {
  // The lease `pursuit run` takes (tools/launcher.hpp), so tests and runs never share a domain.
  const std::optional<int32_t> domain = tools::try_lease_domain(std::chrono::seconds(60));
  if (!domain) ADD_FAILURE() << "no free DDS domain in [1, 200] within 60 s (see $PURSUIT_DOMAIN_LOCKS)";
  return domain.value_or(0);
}

}  // namespace pursuit::testing
