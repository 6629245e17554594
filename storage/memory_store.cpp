#include "storage/memory_store.h"

#include <algorithm>

namespace rad::storage {

void MemoryStore::put(RecordKey key, std::span<const std::byte> bytes) {
  auto& slot = records_[key];
  bytes_ -= slot.size();
  slot.assign(bytes.begin(), bytes.end());
  bytes_ += slot.size();
}

std::optional<std::vector<std::byte>> MemoryStore::get(RecordKey key) const {
  const auto it = records_.find(key);
  if (it == records_.end()) return std::nullopt;
  return it->second;
}

std::vector<RecordKey> MemoryStore::keys() const {
  std::vector<RecordKey> out;
  out.reserve(records_.size());
  for (const auto& [key, bytes] : records_) out.push_back(key);
  std::sort(out.begin(), out.end(), [](const RecordKey& a, const RecordKey& b) {
    return a.kind != b.kind ? a.kind < b.kind : a.id < b.id;
  });
  return out;
}

bool MemoryStore::contains(RecordKey key) const { return records_.contains(key); }

}  // namespace rad::storage
