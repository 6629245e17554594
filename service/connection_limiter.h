#pragma once
// Admission of connections: at most so many open at once in all, and from one client address.
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace rad::service {

class ConnectionLimiter {
 public:
  ConnectionLimiter(size_t max_total, size_t max_per_address) : max_total_(max_total), max_per_address_(max_per_address) {}

  // An admitted connection; it leaves the counts when this goes out of scope.
  class Ticket {
   public:
    Ticket(ConnectionLimiter& limiter, std::string address) : limiter_(&limiter), address_(std::move(address)) {}
    ~Ticket();
    Ticket(Ticket&& other) noexcept : limiter_(other.limiter_), address_(std::move(other.address_)) {
      other.limiter_ = nullptr;
    }
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;
    Ticket& operator=(Ticket&&) = delete;

   private:
    ConnectionLimiter* limiter_;
    std::string address_;
  };

  enum class Refusal { none, total, address };
  struct Admission {
    std::optional<Ticket> ticket;
    Refusal refusal = Refusal::none;
  };
  Admission admit(const std::string& address);
  size_t open() const;

 private:
  void release(const std::string& address);
  size_t max_total_;
  size_t max_per_address_;
  mutable std::mutex mutex_;
  size_t total_ = 0;
  std::map<std::string, size_t> per_address_;
};

}  // namespace rad::service
