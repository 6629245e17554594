#pragma once
#include "storage/element_store.h"

#include <unordered_map>

namespace rad::storage {

class MemoryStore final : public ElementStore {
 public:
  void put(RecordKey key, std::span<const std::byte> bytes) override;
  std::optional<std::vector<std::byte>> get(RecordKey key) const override;
  bool contains(RecordKey key) const override;
  std::vector<RecordKey> keys() const override;
  size_t recordCount() const override { return records_.size(); }
  size_t byteCount() const override { return bytes_; }
  void checkpoint() override {}

 private:
  struct KeyHash {
    size_t operator()(const RecordKey& k) const {
      return std::hash<uint64_t>{}(k.id * 8 + static_cast<uint64_t>(k.kind));
    }
  };
  std::unordered_map<RecordKey, std::vector<std::byte>, KeyHash> records_;
  size_t bytes_ = 0;
};

}  // namespace rad::storage
