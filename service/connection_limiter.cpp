#include "service/connection_limiter.h"

namespace rad::service {

ConnectionLimiter::Ticket::~Ticket() {
  if (limiter_) limiter_->release(address_);
}

ConnectionLimiter::Admission ConnectionLimiter::admit(const std::string& address) {
  std::lock_guard lock(mutex_);
  if (total_ >= max_total_) return {std::nullopt, Refusal::total};
  size_t& mine = per_address_[address];
  if (mine >= max_per_address_) return {std::nullopt, Refusal::address};
  ++mine;
  ++total_;
  return {Ticket(*this, address), Refusal::none};
}

size_t ConnectionLimiter::open() const {
  std::lock_guard lock(mutex_);
  return total_;
}

void ConnectionLimiter::release(const std::string& address) {
  std::lock_guard lock(mutex_);
  --total_;
  if (const auto it = per_address_.find(address); it != per_address_.end() && --it->second == 0) per_address_.erase(it);
}

}  // namespace rad::service
