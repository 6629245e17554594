#pragma once
// A store that reads through to another and keeps what is put in memory: a solve on a frozen
// mesh (a light group) reads the bake's hierarchies and links from the bake's store and leaves
// it as the bake wrote it, so a checkpoint, a resume and store.bin stay the all-on bake's.
#include "storage/element_store.h"
#include "storage/memory_store.h"

namespace rad::storage {

class OverlayStore final : public ElementStore {
 public:
  explicit OverlayStore(const ElementStore& base) : base_(base) {}
  void put(RecordKey key, std::span<const std::byte> bytes) override { overlay_.put(key, bytes); }
  std::optional<std::vector<std::byte>> get(RecordKey key) const override;
  bool getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const override;
  bool contains(RecordKey key) const override { return overlay_.contains(key) || base_.contains(key); }
  std::vector<RecordKey> keys() const override;
  // Both stores' records: a key in both counts twice.
  size_t recordCount() const override { return overlay_.recordCount() + base_.recordCount(); }
  size_t byteCount() const override { return overlay_.byteCount() + base_.byteCount(); }
  void checkpoint() override {}  // nothing of it is kept

 private:
  const ElementStore& base_;
  MemoryStore overlay_;
};

}  // namespace rad::storage
