#pragma once
// Built-in experiment profiles: `--config profile:NAME`. profile:paper is examples/paper.toml (the
// fidelity study's chosen readings, the default of `pursuit run`), compiled in so that the program
// runs it from any folder; profile:literal is every key at its default (the literal reading of
// the paper, like examples/base.toml).

#include <string>

namespace pursuit::tools {

/// The prefix that names a built-in profile instead of a file.
inline constexpr const char* kProfilePrefix = "profile:";
/// What `pursuit run`, `pursuit sweep` (without sweep.config) and `pursuit config` start from.
inline constexpr const char* kDefaultProfile = "profile:paper";

/// True if `path` names a built-in profile ("profile:...").
bool is_profile(const std::string& path);
/// The TOML text of profile `name` ("paper", "literal"); throws ConfigError naming the known ones.
std::string profile_text(const std::string& name);

}  // namespace pursuit::tools
