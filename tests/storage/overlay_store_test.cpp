// storage/overlay_store: reads through to the bake's store, keeps what is put in memory, and
// leaves the bake's store (a SQLite file on disk) exactly as it was.
#include "storage/overlay_store.h"
#include "storage/sqlite_store.h"

#include "tests/test_paths.h"

#include <gtest/gtest.h>

namespace rad::storage {
namespace {

std::vector<std::byte> bytesOf(uint8_t seed, size_t size) {
  std::vector<std::byte> b(size);
  for (size_t i = 0; i < size; ++i) b[i] = static_cast<std::byte>(seed + i);
  return b;
}

TEST(OverlayStore, ReadsThroughAndKeepsItsWritesFromTheBase) {
  const auto file = test::freshTempDir("overlay_store") / "bake.sqlite";
  const RecordKey h0{RecordKind::hierarchy, 0}, h1{RecordKind::hierarchy, 1}, l0{RecordKind::links, 0};
  {
    SqliteStore base(file);
    base.put(h0, bytesOf(1, 100));
    base.put(l0, bytesOf(2, 50));
    base.checkpoint();
    OverlayStore overlay(base);
    EXPECT_EQ(overlay.get(h0), bytesOf(1, 100)) << "read through";
    overlay.put(h0, bytesOf(9, 10));
    overlay.put(h1, bytesOf(8, 20));
    overlay.checkpoint();
    EXPECT_EQ(overlay.get(h0), bytesOf(9, 10)) << "its own write first";
    EXPECT_EQ(overlay.get(h1), bytesOf(8, 20));
    std::vector<std::byte> into(50);
    EXPECT_TRUE(overlay.getInto(l0, 0, [&](size_t size, std::span<const std::byte>) {
      EXPECT_EQ(size, 50u);
      return std::vector<std::span<std::byte>>{into};
    }));
    EXPECT_EQ(into, bytesOf(2, 50));
    EXPECT_TRUE(overlay.contains(l0));
    EXPECT_EQ(overlay.keys(), (std::vector<RecordKey>{h0, h1, l0}));
    EXPECT_EQ(base.get(h0), bytesOf(1, 100)) << "the base is unchanged";
    EXPECT_FALSE(base.contains(h1));
  }
  SqliteStore reopened(file);
  EXPECT_EQ(reopened.get(h0), bytesOf(1, 100));
  EXPECT_FALSE(reopened.contains(h1));
  EXPECT_EQ(reopened.recordCount(), 2u);
}

}  // namespace
}  // namespace rad::storage
