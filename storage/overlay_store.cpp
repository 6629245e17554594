#include "storage/overlay_store.h"

#include <algorithm>

namespace rad::storage {

std::optional<std::vector<std::byte>> OverlayStore::get(RecordKey key) const {
  if (auto mine = overlay_.get(key)) return mine;
  return base_.get(key);
}

bool OverlayStore::getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const {
  return overlay_.contains(key) ? overlay_.getInto(key, head_bytes, layout) : base_.getInto(key, head_bytes, layout);
}

std::vector<RecordKey> OverlayStore::keys() const {
  std::vector<RecordKey> all = base_.keys();
  const std::vector<RecordKey> mine = overlay_.keys();
  all.insert(all.end(), mine.begin(), mine.end());
  const auto order = [](const RecordKey& a, const RecordKey& b) {
    return a.kind != b.kind ? a.kind < b.kind : a.id < b.id;
  };
  std::sort(all.begin(), all.end(), order);
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

}  // namespace rad::storage
