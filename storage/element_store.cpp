#include "storage/element_store.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace rad::storage {

void ElementStore::putPieces(RecordKey key, RecordPieces pieces) {
  std::vector<std::byte> joined;
  for (const auto& piece : pieces) joined.insert(joined.end(), piece.begin(), piece.end());
  put(key, joined);
}

LayoutFiller::LayoutFiller(std::vector<std::span<std::byte>> buffers) : buffers_(std::move(buffers)) {
  for (const auto& b : buffers_) size_ += b.size();
}

void LayoutFiller::append(std::span<const std::byte> bytes) {
  while (!bytes.empty()) {
    while (buffer_ < buffers_.size() && filled_ == buffers_[buffer_].size()) ++buffer_, filled_ = 0;
    if (buffer_ == buffers_.size()) throw std::runtime_error("the record is longer than its layout");
    const size_t take = std::min(bytes.size(), buffers_[buffer_].size() - filled_);
    std::copy_n(bytes.begin(), take, buffers_[buffer_].begin() + static_cast<std::ptrdiff_t>(filled_));
    filled_ += take;
    bytes = bytes.subspan(take);
  }
}

void copyIntoLayout(std::span<const std::byte> bytes, const RecordLayout& layout, size_t head_bytes) {
  LayoutFiller filler(layout(bytes.size(), bytes.first(std::min(head_bytes, bytes.size()))));
  if (filler.size() > bytes.size()) throw std::runtime_error("the record is shorter than its layout");
  filler.append(bytes);
}

bool ElementStore::getInto(RecordKey key, size_t head_bytes, const RecordLayout& layout) const {
  const auto bytes = get(key);
  if (!bytes) return false;
  copyIntoLayout(*bytes, layout, head_bytes);
  return true;
}

}  // namespace rad::storage
