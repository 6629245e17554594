#include "service/connection_stream.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rad::service {
namespace {

using Clock = ConnectionStream::Clock;
constexpr size_t kReadChunk = 16 * 1024;
// Waits are cut in slices this long so that a stopping server is noticed.
constexpr std::chrono::milliseconds kStopCheck{200};

thread_local std::string t_read_failure;

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

const std::string& readFailureOnThisThread() { return t_read_failure; }

void socketAddress(socket_t sock, bool peer, std::string& ip, int& port) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  auto* raw = reinterpret_cast<sockaddr*>(&address);
  ip.clear();
  port = 0;
  if ((peer ? ::getpeername(sock, raw, &length) : ::getsockname(sock, raw, &length)) != 0) return;
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&address);
    ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
    port = ntohs(v4->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&address);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
    port = ntohs(v6->sin6_port);
  }
  ip = text;
}

ConnectionStream::ConnectionStream(socket_t sock, const HttpLimits& limits, const std::atomic<socket_t>& server_socket)
    : sock_(sock), limits_(limits), server_socket_(server_socket) {}

ConnectionStream::Wait ConnectionStream::waitFor(short events, Clock::time_point deadline) const {
  while (server_socket_ != INVALID_SOCKET) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return Wait::timed_out;
    pollfd fd{sock_, events, 0};
    const int r = ::poll(&fd, 1, static_cast<int>(std::min(left, kStopCheck).count()));
    if (r > 0) return Wait::ready;
    if (r < 0 && errno != EINTR) return Wait::failed;
  }
  return Wait::failed;
}

ConnectionStream::Wait ConnectionStream::fill(Clock::time_point deadline) {
  if (offset_ > 0) {
    pending_.erase(0, offset_);
    offset_ = 0;
  }
  if (const Wait w = waitFor(POLLIN, deadline); w != Wait::ready) return w;
  const size_t old = pending_.size();
  pending_.resize(old + kReadChunk);
  ssize_t n;
  do {
    n = ::recv(sock_, pending_.data() + old, kReadChunk, 0);
  } while (n < 0 && errno == EINTR);
  pending_.resize(old + static_cast<size_t>(std::max<ssize_t>(n, 0)));
  return n > 0 ? Wait::ready : Wait::failed;
}

ConnectionStream::Head ConnectionStream::readHead() {
  t_read_failure.clear();
  if (buffered() == 0 && waitFor(POLLIN, after(limits_.idle_timeout_s)) != Wait::ready) return Head::closed;
  const auto deadline = after(limits_.header_timeout_s);
  size_t scanned = 0;  // bytes of the head (after offset_) already searched for its end
  size_t lines = 0;
  while (true) {
    const char* head = pending_.data() + offset_;
    for (; scanned < buffered(); ++scanned) {
      if (head[scanned] != '\n') continue;
      // A request line, header lines, and the empty line that ends them.
      if (scanned >= 3 && std::memcmp(head + scanned - 3, "\r\n\r\n", 4) == 0) {
        if (scanned + 1 > limits_.max_header_bytes) return Head::too_large;
        body_start_ = Clock::now();
        body_received_ = 0;
        return Head::complete;
      }
      if (++lines > limits_.max_headers + 1) return Head::too_many;
      if (scanned + 1 > limits_.max_header_bytes) return Head::too_large;
    }
    if (scanned > limits_.max_header_bytes) return Head::too_large;
    if (const Wait w = fill(deadline); w != Wait::ready) return w == Wait::timed_out ? Head::timed_out : Head::closed;
  }
}

Clock::time_point ConnectionStream::bodyDeadline() const {
  const double allowed = limits_.header_timeout_s + static_cast<double>(body_received_) / limits_.min_body_rate;
  return body_start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(allowed));
}

bool ConnectionStream::is_readable() const { return buffered() > 0 || waitFor(POLLIN, bodyDeadline()) == Wait::ready; }

bool ConnectionStream::is_writable() const { return waitFor(POLLOUT, after(limits_.write_timeout_s)) == Wait::ready; }

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (buffered() == 0) {
    if (const Wait w = fill(bodyDeadline()); w != Wait::ready) {
      failed_ = true;
      if (w == Wait::timed_out)
        t_read_failure = "the request body arrived slower than " + std::to_string(static_cast<long long>(limits_.min_body_rate)) +
                         " bytes/s (--min-body-rate)";
      return -1;
    }
    body_received_ += buffered();
  }
  const size_t n = std::min(size, buffered());
  std::memcpy(ptr, pending_.data() + offset_, n);
  offset_ += n;
  return static_cast<ssize_t>(n);
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  if (!is_writable()) return -1;
  ssize_t n;
  do {
    n = ::send(sock_, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  return n;
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const { socketAddress(sock_, true, ip, port); }

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const { socketAddress(sock_, false, ip, port); }

}  // namespace rad::service
