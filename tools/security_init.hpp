#pragma once
// `pursuit security init DIR`: the DDS-Security folder of a run (bus/dds/security_options.hpp has
// its layout). Debian's openssl makes the keys, certificates and S/MIME signatures; this file
// writes the XML it signs: one governance for the domain and one permissions grant per identity.

#include <string>
#include <vector>

namespace pursuit::tools {

/// The topics one identity may write and read, for a run of up to `chasers` chasers.
struct TopicGrant {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};
/// What `identity` (world, escapee, chaser<K>, tool) may do; who publishes what is DESIGN.md's
/// topic table as the nodes use it.
TopicGrant topic_grant(const std::string& identity, int chasers);
/// Every identity of a run of `chasers` chasers.
std::vector<std::string> security_identities(int chasers);

/// The governance XML: every pursuit/* topic access-controlled and encrypted, no unauthenticated
/// participant, on every domain a run can pick.
std::string governance_xml();
/// The permissions XML of `identity`, valid from `not_before` to `not_after` (UTC, xs:dateTime).
std::string permissions_xml(const std::string& identity, int chasers, const std::string& not_before,
                            const std::string& not_after);

/// Makes the folder with `openssl`: CA, governance, and per identity a key, a certificate and
/// signed permissions, valid for `days` days. Refuses a folder that already has a ca.pem. Throws
/// std::runtime_error naming the step and file that failed.
void security_init(const std::string& dir, int chasers, int days);

}  // namespace pursuit::tools
