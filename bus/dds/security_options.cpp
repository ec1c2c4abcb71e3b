#include "bus/dds/security_options.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bus/messages.hpp"

namespace pursuit::bus {
namespace {

namespace fs = std::filesystem;

// The first `limit` bytes of a file, or nothing if it cannot be read.
bool read_head(const std::string& path, std::size_t limit, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out->assign(limit, '\0');
  in.read(out->data(), static_cast<std::streamsize>(limit));
  out->resize(static_cast<std::size_t>(in.gcount()));
  return true;
}

// "" if `path` is a readable regular file holding `marker`, else what is wrong with it.
std::string check_file(const std::string& path, const char* what, const char* marker) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) return path + ": missing (" + what + "; made by `pursuit security init`)";
  if (!fs::is_regular_file(st)) return path + ": not a regular file (" + what + ")";
  std::string head;
  if (!read_head(path, 64 * 1024, &head)) return path + ": cannot be read (" + what + ")";
  if (head.find(marker) == std::string::npos) {
    return path + ": not the " + what + " (no '" + marker + "' in it)";
  }
  return "";
}

}  // namespace

std::string security_identity(int32_t self_id) {
  if (self_id == kWorldId) return "world";
  if (self_id == kEscapeeId) return "escapee";
  if (self_id >= 1 && self_id <= kMaxChasers) return "chaser" + std::to_string(self_id);
  if (self_id >= kFirstToolId) return "tool";
  return "";
}

SecurityFiles security_files(const std::string& dir, const std::string& identity) {
  std::error_code ec;
  fs::path root = fs::absolute(dir, ec);
  if (ec) root = dir;
  root = root.lexically_normal();
  SecurityFiles f;
  f.ca = (root / "ca.pem").string();
  f.governance = (root / "governance.p7s").string();
  f.permissions = (root / "permissions" / (identity + ".p7s")).string();
  f.certificate = (root / "identities" / (identity + ".pem")).string();
  f.private_key = (root / "identities" / (identity + ".key")).string();
  return f;
}

std::string check_security_files(const std::string& dir, const std::string& identity) {
  if (identity.empty()) return "security: this process has no identity to sign in with";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "security.dir: " + dir + " is not a folder (`pursuit security init " + dir + "` makes one)";
  const SecurityFiles f = security_files(dir, identity);
  // S/MIME files: the signed part says so in its headers; PEM files by their armour lines.
  const struct {
    const std::string& path;
    const char* what;
    const char* marker;
  } kFiles[] = {
      {f.ca, "PEM certificate of the CA", "-----BEGIN CERTIFICATE-----"},
      {f.governance, "S/MIME signed governance", "pkcs7-signature"},
      {f.permissions, "S/MIME signed permissions", "pkcs7-signature"},
      {f.certificate, "PEM certificate of this identity", "-----BEGIN CERTIFICATE-----"},
      {f.private_key, "PEM private key of this identity", "PRIVATE KEY-----"},
  };
  for (const auto& file : kFiles) {
    const std::string bad = check_file(file.path, file.what, file.marker);
    if (!bad.empty()) return "security: " + bad;
  }
  return "";
}

}  // namespace pursuit::bus
