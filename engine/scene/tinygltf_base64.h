#pragma once
// tinygltf 2.7 exports its base64 coder from libtinygltf but declares it only inside its
// implementation section (TINYGLTF_IMPLEMENTATION); the declarations are repeated here so the
// importer and exporter use it rather than a second hand-written one.
#include <string>

namespace tinygltf {
std::string base64_encode(unsigned char const* bytes, unsigned int len);
std::string base64_decode(std::string const& s);
}  // namespace tinygltf
