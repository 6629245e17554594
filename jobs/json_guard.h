#pragma once
// A look at untrusted JSON text before any JSON parser sees it: nlohmann-json and tinygltf parse
// recursively (a glTF nested 100,000 levels deep crashed the bake with SIGSEGV) and refuse
// invalid UTF-8 with messages that quote it.
#include <cstddef>
#include <string>
#include <string_view>

namespace rad::jobs {

// Deeper than this no glTF or job spec needs to go (a glTF's deepest is about 8).
constexpr size_t kMaxJsonDepth = 64;

// Throws InputError "WHAT: ..." when `text` is not valid UTF-8 or nests arrays and objects deeper
// than `max_depth`, with the byte where it happens.
void checkJsonText(std::string_view text, const std::string& what, size_t max_depth = kMaxJsonDepth);

}  // namespace rad::jobs
