#pragma once
// Fast DDS shared-memory port files of one DDS domain, so that a test checks (and removes) only
// what its own processes could have made, even while other tests run beside it.

#include <set>
#include <string>

namespace pursuit::testing {

/// The /dev/shm files of `domain`'s ports (fastrtps_port<P>, sem.fastrtps_port<P>_mutex, ...),
/// P in [7400 + 250 * domain, 7400 + 250 * (domain + 1)).
std::set<std::string> domain_shm_files(int domain);

}  // namespace pursuit::testing
