#pragma once
// cpp-httplib's Server with the HTTP-layer limits of http_limits.h. The Debian 12 library
// (0.11.4, a shared library, so its compile-time macros are fixed) caps one header line at 8 KiB
// but neither the number of lines nor their total, answers an over-long line with 400, gives
// each recv() its own timeout (a client sending a byte every few seconds is never cut off),
// serves connections from a pool of eight threads, and has no per-address limit. Its connection
// entry point is a virtual function, so this class takes each accepted socket itself: admits it
// (connection_limiter.h), reads its heads under the limits (connection_stream.h), and hands
// each request to the library's request processing, one thread per connection
// (connection_threads.h).
#include "service/connection_limiter.h"
#include "service/http_limits.h"

#include <httplib.h>

namespace rad::service {

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(HttpLimits limits);
  size_t openConnections() const { return limiter_.open(); }
  // After binding: the library listens with a backlog of 5 (fixed in the shared library), so a
  // burst of connections has its SYNs dropped and retried a second later; Linux lets a listening
  // socket's backlog be raised by listening again.
  void widenBacklog();

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool serveConnection(socket_t sock, const std::string& remote);
  HttpLimits limits_;
  ConnectionLimiter limiter_;
};

}  // namespace rad::service
