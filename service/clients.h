#pragma once
// The endpoint's named clients, from a clients file (--clients-file): one client a line,
//   NAME ROLE SHA256
// NAME letters, digits, '.', '_', '-'; ROLE "submit" (its own jobs) or "admin" (every job, and
// /metrics); SHA256 the lowercase hex SHA-256 of the client's token, so the file holds no
// token. '#' starts a comment. Re-read on SIGHUP; a file that does not read keeps the old list.
#include <filesystem>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

namespace rad::service {

enum class Role { submit, admin };

struct Client {
  std::string name;
  Role role = Role::submit;
};

// The lowercase hex SHA-256 of `text`.
std::string sha256Hex(std::string_view text);

class ClientRegistry {
 public:
  // Throws InputError naming the file and line when it does not read.
  explicit ClientRegistry(std::filesystem::path file);
  // Reads the file again; throws (and keeps the old list) when it does not read.
  void reload();
  // The client whose token this is.
  std::optional<Client> find(std::string_view token) const;
  size_t size() const;

 private:
  struct Entry {
    Client client;
    std::string hash;
  };
  static std::vector<Entry> read(const std::filesystem::path& file);
  std::filesystem::path file_;
  mutable std::shared_mutex mutex_;
  std::vector<Entry> entries_;
};

}  // namespace rad::service
