#pragma once
// Names of Fast DDS 2.9.1's /dev/shm files, made up for the tests that sweep /dev/shm.

#include <sys/types.h>

#include <string>

namespace pursuit::testing {

/// A data-sharing pool name of a writer in process `pid` (its GUID prefix's bytes 4-5, low 16
/// bits first), never made before: the rest of the prefix and the entity id are random.
std::string pool_name(pid_t pid);

}  // namespace pursuit::testing
