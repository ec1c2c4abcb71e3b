#include "tests/support/http_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdlib>

namespace pursuit::testing {

HttpReply http_raw(int port, const std::string& raw, int timeout_ms) {
  HttpReply reply;
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return reply;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return reply;
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  auto left_ms = [&] {
    return static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count());
  };
  // Send what we can; a server may answer (and close) before it read everything.
  std::size_t sent = 0;
  while (sent < raw.size() && left_ms() > 0) {
    pollfd p{fd, POLLOUT, 0};
    if (poll(&p, 1, left_ms()) <= 0 || !(p.revents & POLLOUT)) break;
    const ssize_t n = send(fd, raw.data() + sent, raw.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string in;
  while (left_ms() > 0) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, left_ms()) <= 0) break;
    char buf[4096];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    in.append(buf, static_cast<std::size_t>(n));
    // A whole reply (headers and Content-Length bytes) ends the read: a kept-alive connection
    // would otherwise wait for the timeout.
    const auto head = in.find("\r\n\r\n");
    if (head == std::string::npos) continue;
    std::string lower = in.substr(0, head);
    for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const auto cl = lower.find("\r\ncontent-length:");
    if (cl != std::string::npos && in.size() >= head + 4 + std::strtoull(lower.c_str() + cl + 17, nullptr, 10)) break;
  }
  close(fd);
  const auto head_end = in.find("\r\n\r\n");
  if (in.compare(0, 9, "HTTP/1.1 ") != 0 || head_end == std::string::npos) return reply;
  reply.status = std::atoi(in.c_str() + 9);
  reply.headers = in.substr(0, head_end);
  reply.body = in.substr(head_end + 4);
  return reply;
}

HttpReply http_get(int port, const std::string& path, int timeout_ms) {
  return http_raw(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n", timeout_ms);
}

HttpReply http_post(int port, const std::string& path, const std::string& body, int timeout_ms) {
  return http_raw(port,
                  "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n"
                  "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                      "\r\n\r\n" + body,
                  timeout_ms);
}

}  // namespace pursuit::testing
