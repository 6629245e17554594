#include "storage/snapshot.h"

#include "storage/checksum.h"

#include <array>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace rad::storage {
namespace {

constexpr std::array<char, 8> kMagic = {'R', 'A', 'D', 'S', 'T', 'O', 'R', '1'};

template <typename T>
void writeValue(std::ofstream& out, Checksum& sum, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
  sum.add(&value, sizeof(T));
}

template <typename T>
T readValue(std::ifstream& in, Checksum& sum, const std::filesystem::path& path) {
  T value{};
  if (!in.read(reinterpret_cast<char*>(&value), sizeof(T)))
    throw std::runtime_error(path.string() + ": element store is truncated");
  sum.add(&value, sizeof(T));
  return value;
}

}  // namespace

void saveSnapshot(const ElementStore& store, const std::filesystem::path& path) {
  const std::filesystem::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(temp.string() + ": cannot write the element store");
    Checksum sum;
    out.write(kMagic.data(), kMagic.size());
    const auto keys = store.keys();
    writeValue(out, sum, static_cast<uint64_t>(keys.size()));
    for (const RecordKey& key : keys) {
      const auto bytes = store.get(key);
      writeValue(out, sum, static_cast<uint8_t>(key.kind));
      writeValue(out, sum, key.id);
      writeValue(out, sum, static_cast<uint64_t>(bytes->size()));
      out.write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
      sum.add(bytes->data(), bytes->size());
    }
    out.write(reinterpret_cast<const char*>(&sum.value), sizeof(sum.value));
    if (!out.flush()) throw std::runtime_error(temp.string() + ": cannot write the element store");
  }
  std::filesystem::rename(temp, path);
}

void loadSnapshot(ElementStore& store, const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the element store");
  const auto file_size = std::filesystem::file_size(path);
  std::array<char, 8> magic{};
  if (!in.read(magic.data(), magic.size()) || magic != kMagic)
    throw std::runtime_error(path.string() + ": not a radiosity element store");
  Checksum sum;
  const auto count = readValue<uint64_t>(in, sum, path);
  for (uint64_t i = 0; i < count; ++i) {
    const auto kind = readValue<uint8_t>(in, sum, path);
    const auto id = readValue<uint64_t>(in, sum, path);
    const auto size = readValue<uint64_t>(in, sum, path);
    if (size > file_size) throw std::runtime_error(path.string() + ": element store record " +
                                                   std::to_string(i) + " has an impossible size");
    std::vector<std::byte> bytes(size);
    if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
      throw std::runtime_error(path.string() + ": element store is truncated");
    sum.add(bytes.data(), bytes.size());
    store.put({static_cast<RecordKind>(kind), id}, bytes);
  }
  uint64_t stored = 0;
  if (!in.read(reinterpret_cast<char*>(&stored), sizeof(stored)) || stored != sum.value)
    throw std::runtime_error(path.string() + ": element store checksum does not match");
}

}  // namespace rad::storage
