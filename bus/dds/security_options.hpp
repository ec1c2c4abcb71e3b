#pragma once
// DDS-Security of one participant (Fast DDS builtin plugins: PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC encryption). It is the [security] section of an experiment file
// (bus/params.hpp convention), but per process: every machine keeps the folder where it likes, so
// it is not part of the experiment text the world publishes, and each process signs in with its
// own identity (world, escapee, chaser<K>, tool). The folder is what `pursuit security init` makes:
//
//   DIR/ca.pem                      the CA certificate (identities and permissions)
//   DIR/governance.p7s              the signed domain rules (every pursuit/* topic protected)
//   DIR/permissions/<name>.p7s      the signed grant of one identity: topics it may write and read
//   DIR/identities/<name>.pem       its certificate (subject CN=<name>, signed by the CA)
//   DIR/identities/<name>.key       its private key: the one secret a machine must keep

#include <cstdint>
#include <string>

namespace pursuit::bus {

/// DDS-Security options of one process; `dir` empty = off.
struct SecurityOptions {
  std::string dir;       // folder made by `pursuit security init`
  std::string identity;  // per process, set by the main: empty = security_identity(self id)

  /// The [security] keys (bus/params.hpp convention).
  template <class V>
  void visit(V& v) {
    v("dir", dir, "DDS-Security folder of `pursuit security init` (empty = security off)");
  }
  /// No cross-field rules: the folder's files are checked by check_security_files, per identity.
  std::string check() const { return ""; }
  bool enabled() const { return !dir.empty(); }
};

/// The identity a process of robot or tool id `self_id` signs in with: "world", "escapee",
/// "chaser<K>", "tool" (ids >= kFirstToolId); "" for an id that has none.
std::string security_identity(int32_t self_id);

/// The files one identity uses, as absolute paths.
struct SecurityFiles {
  std::string ca;
  std::string governance;
  std::string permissions;
  std::string certificate;
  std::string private_key;
};
/// The files of `identity` in `dir` (made absolute).
SecurityFiles security_files(const std::string& dir, const std::string& identity);

/// "" if every file of `identity` in `dir` is there and has the shape Fast DDS reads (PEM
/// certificate and key, S/MIME signed XML), else one line naming the file and what is wrong.
std::string check_security_files(const std::string& dir, const std::string& identity);

}  // namespace pursuit::bus
