#pragma once
// The CPU a test runs on, for the tests that show a run does not depend on it.

namespace pursuit::testing {

/// Put before a command, it makes glibc pick the libm code of a CPU without FMA and AVX2.
inline constexpr const char* kWithoutFmaEnv = "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA ";

/// True if this CPU has FMA (/proc/cpuinfo): else kWithoutFmaEnv changes nothing, and a test that
/// compares runs with and without it has nothing to compare.
bool cpu_has_fma();

}  // namespace pursuit::testing
