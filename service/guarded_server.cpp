#include "service/guarded_server.h"

#include "jobs/log.h"
#include "service/connection_stream.h"
#include "service/connection_threads.h"

#include <nlohmann/json.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace rad::service {
namespace {

// What a refused client may still send before the connection is reset under it.
constexpr size_t kMaxDrain = 1 << 20;

std::string seconds(double s) {
  std::string text = std::to_string(s);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.ends_with('.')) text.pop_back();
  return text;
}

// Answers outside the library (it has not parsed a request), then closes. With `linger`, the rest
// of what the client sends is drained (up to 1 MiB, for up to a second) so that the answer is not
// lost to a reset.
void answerAndClose(socket_t sock, int status, const std::string& reason, const std::string& message,
                    const std::string& remote, bool linger = true) {
  const std::string body = nlohmann::json{{"error", message}}.dump() + "\n";
  std::string answer = "HTTP/1.1 " + std::to_string(status) + " " + reason +
                       "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " +
                       std::to_string(body.size()) + "\r\n";
  if (status == 429 || status == 503) answer += "Retry-After: 1\r\n";
  answer += "\r\n" + body;
  ::send(sock, answer.data(), answer.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  jobs::logEvent("http_refused", {{"status", status}, {"remote", remote}, {"error", message}}, jobs::LogLevel::warning);
  if (!linger) return;
  ::shutdown(sock, SHUT_WR);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  char sink[16384];
  size_t drained = 0;
  for (pollfd fd{sock, POLLIN, 0}; drained < kMaxDrain && std::chrono::steady_clock::now() < until && ::poll(&fd, 1, 100) >= 0;) {
    const ssize_t n = (fd.revents & POLLIN) ? ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) : -1;
    if (n == 0) break;
    drained += static_cast<size_t>(std::max<ssize_t>(n, 0));
  }
  jobs::logEvent("http_refused", {{"status", status}, {"remote", remote}, {"error", message}}, jobs::LogLevel::warning);
}

}  // namespace

GuardedServer::GuardedServer(HttpLimits limits)
    : limits_(limits), limiter_(limits.max_connections, limits.max_connections_per_client) {
  new_task_queue = [] { return new ConnectionThreads(); };
}

void GuardedServer::widenBacklog() {
  if (svr_sock_ != INVALID_SOCKET) ::listen(svr_sock_, SOMAXCONN);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  std::string remote;
  int port = 0;
  socketAddress(sock, true, remote, port);
  bool served = false;
  auto admission = limiter_.admit(remote);
  if (admission.refusal == ConnectionLimiter::Refusal::total)
    answerAndClose(sock, 503, "Service Unavailable",
                   "the server has " + std::to_string(limits_.max_connections) + " connections open (--max-connections)",
                   remote, false);
  else if (admission.refusal == ConnectionLimiter::Refusal::address)
    answerAndClose(sock, 429, "Too Many Requests",
                   remote + " has " + std::to_string(limits_.max_connections_per_client) +
                       " connections open (--max-connections-per-client)",
                   remote, false);
  else
    served = serveConnection(sock, remote);
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return served;
}

bool GuardedServer::serveConnection(socket_t sock, const std::string& remote) {
  ConnectionStream stream(sock, limits_, svr_sock_);
  bool served = false;
  for (size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
    switch (stream.readHead()) {
      case ConnectionStream::Head::complete:
        break;
      case ConnectionStream::Head::closed:
        return served;
      case ConnectionStream::Head::timed_out:
        answerAndClose(sock, 408, "Request Timeout",
                       "the request line and headers did not arrive within " + seconds(limits_.header_timeout_s) +
                           " s (--header-timeout)",
                       remote);
        return false;
      case ConnectionStream::Head::too_large:
        answerAndClose(sock, 431, "Request Header Fields Too Large",
                       "the request line and headers are larger than " + std::to_string(limits_.max_header_bytes) +
                           " bytes (--max-header-bytes)",
                       remote);
        return false;
      case ConnectionStream::Head::too_many:
        answerAndClose(sock, 431, "Request Header Fields Too Large",
                       "the request has more than " + std::to_string(limits_.max_headers) + " header lines (--max-headers)",
                       remote);
        return false;
    }
    bool closed = false;
    served = process_request(stream, left == 1, closed, nullptr);
    if (!served || closed || stream.failed()) return served;
  }
  return served;
}

}  // namespace rad::service
