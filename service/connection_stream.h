#pragma once
// One client connection as cpp-httplib's Stream, with the deadlines the library lacks: the
// request line and headers are read here first, against a deadline and size and count caps,
// before the library sees a byte; the body must keep up a minimum rate; every wait ends when
// the server stops.
#include "service/http_limits.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <string>

namespace rad::service {

class ConnectionStream : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;
  // `server_socket`: the listening socket, INVALID_SOCKET once the server stops.
  ConnectionStream(socket_t sock, const HttpLimits& limits, const std::atomic<socket_t>& server_socket);

  enum class Head { complete, closed, timed_out, too_large, too_many };
  // Waits (idle timeout) for the next request, then buffers its request line and headers.
  Head readHead();

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return sock_; }
  // A read failed (closed, timed out): where the request ends is unknown, so the connection
  // cannot carry another.
  bool failed() const { return failed_; }

 private:
  size_t buffered() const { return pending_.size() - offset_; }
  enum class Wait { ready, timed_out, failed };
  // Reads what the socket has into the buffer, waiting until `deadline`.
  Wait fill(Clock::time_point deadline);
  Wait waitFor(short events, Clock::time_point deadline) const;
  Clock::time_point bodyDeadline() const;

  socket_t sock_;
  const HttpLimits& limits_;
  const std::atomic<socket_t>& server_socket_;
  std::string pending_;  // read from the socket, not yet given to the library
  size_t offset_ = 0;    // how much of pending_ was given
  Clock::time_point body_start_{};
  uint64_t body_received_ = 0;
  bool failed_ = false;
};

// Why the last read on this thread's connection gave up (the body's rate), or "": cpp-httplib
// gives handlers no way to ask their stream.
const std::string& readFailureOnThisThread();

// The socket's address at either end ("" when it has none).
void socketAddress(socket_t sock, bool peer, std::string& ip, int& port);

}  // namespace rad::service
