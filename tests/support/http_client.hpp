#pragma once
// A minimal HTTP/1.1 client over a POSIX socket to 127.0.0.1, for tests of the web view: it sends
// exactly the bytes it is given (so tests can send malformed requests) and every wait is bounded.

#include <string>

namespace pursuit::testing {

/// What came back: status 0 if the connection failed, closed without a status line, or timed out.
struct HttpReply {
  int status = 0;
  std::string headers;
  std::string body;
};

/// Sends `raw` to 127.0.0.1:`port` and reads until the server closes or `timeout_ms` passes.
HttpReply http_raw(int port, const std::string& raw, int timeout_ms = 5000);
/// GET `path` (Connection: close).
HttpReply http_get(int port, const std::string& path, int timeout_ms = 5000);
/// POST `body` to `path` as application/json (Connection: close).
HttpReply http_post(int port, const std::string& path, const std::string& body, int timeout_ms = 5000);

}  // namespace pursuit::testing
