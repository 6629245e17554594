#pragma once
// A folder under /tmp for one fuzz process, removed when the process exits normally (libFuzzer
// ends a bounded run with exit(), so static destructors run).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace rad::fuzz {

class TempFolder {
 public:
  explicit TempFolder(const std::string& prefix) {
    std::string tmpl = "/tmp/" + prefix + ".XXXXXX";
    if (mkdtemp(tmpl.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    path_ = std::filesystem::canonical(tmpl);
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace rad::fuzz
