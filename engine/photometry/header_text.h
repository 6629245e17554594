#pragma once
// Header text of a photometric file as UTF-8. Manufacturers write IES and EULUMDAT headers in
// whatever 8-bit code page their tool used (Latin-1 and CP1252 mostly); every output that
// carries the text (the photometry command, JSON, logs) needs valid UTF-8.
#include <cstddef>
#include <string>
#include <string_view>

namespace rad::photometry {

// `raw` as UTF-8: well-formed UTF-8 sequences are kept, every other byte is read as CP1252
// (a superset of Latin-1's printable range; the five bytes CP1252 leaves undefined become
// U+FFFD). Control characters become blanks, and the text is cut after `max_chars` characters,
// never inside one.
std::string headerText(std::string_view raw, size_t max_chars = 200);

// Whether `text` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool isValidUtf8(std::string_view text);

}  // namespace rad::photometry
