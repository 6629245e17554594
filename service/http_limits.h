#pragma once
// The HTTP layer's own limits, enforced below cpp-httplib (guarded_server.h says why).
#include <cstddef>

namespace rad::service {

struct HttpLimits {
  size_t max_header_bytes = 64 * 1024;  // request line and headers together; more gets 431
  size_t max_headers = 100;             // header lines; more gets 431
  double header_timeout_s = 10;         // from a request's first byte to the end of its headers; then 408
  double min_body_rate = 16 * 1024;     // the body may take header_timeout_s plus its bytes / this
  double idle_timeout_s = 5;            // a kept-alive connection waiting for its next request
  double write_timeout_s = 30;          // one write of an answer
  size_t max_connections = 512;         // open at once, from everyone; more get 503
  size_t max_connections_per_client = 32;  // open at once from one address; more get 429
};

}  // namespace rad::service
