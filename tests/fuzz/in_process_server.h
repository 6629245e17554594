#pragma once
// cpp-httplib's request processing without a socket: one request's bytes in, the answer's bytes
// out, through the library's own request-line, header, query and multipart parsing, so the
// fuzz targets reach the routes the way a client does.
#include <httplib.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <string_view>

namespace rad::fuzz {

// A connection whose client has sent `input` and then closed.
class MemoryStream : public httplib::Stream {
 public:
  explicit MemoryStream(std::string_view input) : input_(input) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, input_.size() - offset_);
    std::memcpy(ptr, input_.data() + offset_, n);
    offset_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    output_.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "192.0.2.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return INVALID_SOCKET; }
  const std::string& output() const { return output_; }
  size_t remaining() const { return input_.size() - offset_; }

 private:
  std::string_view input_;
  size_t offset_ = 0;
  std::string output_;
};

class InProcessServer : public httplib::Server {
 public:
  // What the server writes to a client that sent `requests` (up to four, kept alive) on one
  // connection.
  std::string answer(std::string_view requests) {
    MemoryStream stream(requests);
    constexpr int kMaxRequests = 4;
    for (int i = 0; i < kMaxRequests && stream.remaining() > 0; ++i) {
      bool closed = false;
      if (!process_request(stream, i + 1 == kMaxRequests, closed, nullptr) || closed) break;
    }
    return stream.output();
  }
};

}  // namespace rad::fuzz
