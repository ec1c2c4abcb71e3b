#pragma once
// DDS domain ids for tests. ctest runs many test processes at once, and some of them remove their
// domain's shared-memory files when they end (and network-namespace hosts share /dev/shm with the
// machine), so two tests on one domain break each other. A test therefore leases its domain: an
// exclusive flock on <tmp>/pursuit-domains/<D>.lock, held until the test process ends (the
// kernel drops it even on a crash), so no two test processes on this machine hold the same domain.

namespace pursuit::testing {

/// A random domain id in [1, 200] that no other live test process holds; the lease lasts until
/// this process exits. Each call leases another domain. Fails the test (and returns 0) when none
/// is free within 60 s.
int lease_domain();

}  // namespace pursuit::testing
