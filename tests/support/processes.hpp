#pragma once
// Finding the processes of a run by their command lines, for the tests that kill or freeze one.

#include <sys/types.h>

#include <string>
#include <vector>

namespace pursuit::testing {

/// The pid of a live process whose command line (arguments joined by spaces) holds every one of
/// `parts`, or -1.
pid_t find_process(const std::vector<std::string>& parts);

}  // namespace pursuit::testing
