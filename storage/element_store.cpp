#include "storage/element_store.h"

#include <algorithm>
#include <stdexcept>

namespace rad::storage {

void ElementStore::putPieces(RecordKey key, RecordPieces pieces) {
  std::vector<std::byte> joined;
  for (const auto& piece : pieces) joined.insert(joined.end(), piece.begin(), piece.end());
  put(key, joined);
}

void copyIntoLayout(std::span<const std::byte> bytes, const RecordLayout& layout, size_t head_bytes) {
  const auto buffers = layout(bytes.size(), bytes.first(std::min(head_bytes, bytes.size())));
  size_t at = 0;
  for (const auto& buffer : buffers) {
    if (buffer.size() > bytes.size() - at) throw std::runtime_error("the record is shorter than its layout");
    std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(at), buffer.size(), buffer.begin());
    at += buffer.size();
  }
  if (at != bytes.size()) throw std::runtime_error("the record is longer than its layout");
}

bool ElementStore::getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const {
  const auto bytes = get(key);
  if (!bytes) return false;
  copyIntoLayout(*bytes, layout, head_bytes);
  return true;
}

}  // namespace rad::storage
