#include "service/clients.h"

#include "engine/core/types.h"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <mutex>
#include <sstream>

namespace rad::service {

std::string sha256Hex(std::string_view text) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(text.data(), text.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) hex += {kHex[digest[i] >> 4], kHex[digest[i] & 15]};
  return hex;
}

namespace {

bool plainName(const std::string& name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

bool sha256Text(const std::string& hash) {
  return hash.size() == 64 && std::all_of(hash.begin(), hash.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
  });
}

// Equal in time that depends on the length alone, so that timing does not reveal a prefix.
bool sameText(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

std::vector<ClientRegistry::Entry> ClientRegistry::read(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open the clients file");
  std::vector<Entry> entries;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string name, role, hash, extra;
    if (!(words >> name)) continue;
    const std::string where = file.string() + ":" + std::to_string(number) + ": ";
    if (!(words >> role >> hash) || (words >> extra)) throw InputError(where + "expected NAME ROLE SHA256");
    if (!plainName(name)) throw InputError(where + "'" + name + "' is not a plain name (letters, digits, . _ -)");
    if (role != "submit" && role != "admin") throw InputError(where + "role '" + role + "' (valid: submit, admin)");
    if (!sha256Text(hash)) throw InputError(where + "the token's SHA-256 must be 64 lowercase hex digits");
    for (const Entry& e : entries)
      if (e.client.name == name || e.hash == hash) throw InputError(where + "client or token listed twice");
    entries.push_back({{name, role == "admin" ? Role::admin : Role::submit}, hash});
  }
  if (entries.empty()) throw InputError(file.string() + ": no clients");
  return entries;
}

ClientRegistry::ClientRegistry(std::filesystem::path file) : file_(std::move(file)), entries_(read(file_)) {}

void ClientRegistry::reload() {
  auto entries = read(file_);
  std::unique_lock lock(mutex_);
  entries_ = std::move(entries);
}

std::optional<Client> ClientRegistry::find(std::string_view token) const {
  const std::string hash = sha256Hex(token);
  std::shared_lock lock(mutex_);
  std::optional<Client> found;
  for (const Entry& e : entries_)  // every entry compared, found or not
    if (sameText(hash, e.hash)) found = e.client;
  return found;
}

size_t ClientRegistry::size() const {
  std::shared_lock lock(mutex_);
  return entries_.size();
}

}  // namespace rad::service
