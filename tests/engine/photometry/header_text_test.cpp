// Photometric header text in any 8-bit code page comes out as UTF-8: each byte of CP1252
// against glibc's iconv, UTF-8 kept as it is, and real files with a Latin-1 header line.
#include "engine/photometry/eulumdat.h"
#include "engine/photometry/header_text.h"
#include "engine/photometry/ies.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <iconv.h>

#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace rad {
namespace {

using photometry::headerText;
using photometry::isValidUtf8;

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// glibc's own CP1252 table, through iconv; nullopt where CP1252 defines no character.
std::optional<std::string> iconvCp1252(std::string in) {
  iconv_t cd = iconv_open("UTF-8", "CP1252");
  if (cd == reinterpret_cast<iconv_t>(-1)) return std::nullopt;
  std::string out(4 * in.size() + 4, '\0');
  char* src = in.data();
  char* dst = out.data();
  size_t src_left = in.size(), dst_left = out.size();
  const size_t rc = iconv(cd, &src, &src_left, &dst, &dst_left);
  iconv_close(cd);
  if (rc == static_cast<size_t>(-1)) return std::nullopt;
  out.resize(out.size() - dst_left);
  return out;
}

TEST(HeaderText, EveryHighCp1252ByteConvertsAsIconvDoes) {
  ASSERT_TRUE(iconvCp1252("a")) << "iconv has no CP1252 here";
  int compared = 0;
  for (int b = 0x80; b <= 0xFF; ++b) {
    const std::string byte(1, static_cast<char>(b));
    const auto expected = iconvCp1252(byte);
    const std::string ours = headerText(byte);
    EXPECT_TRUE(isValidUtf8(ours)) << std::hex << b;
    if (!expected) {
      EXPECT_EQ(ours, "\xEF\xBF\xBD") << std::hex << b;  // U+FFFD where CP1252 has nothing
      continue;
    }
    EXPECT_EQ(ours, *expected) << "byte 0x" << std::hex << b;
    ++compared;
  }
  EXPECT_EQ(compared, 123);  // 128 high bytes, five undefined
}

TEST(HeaderText, Utf8IsKeptAndOnlyTheBadBytesAreConverted) {
  EXPECT_EQ(headerText("Lumi\xC3\xA8re 50\xC2\xB0 \xE2\x82\xAC \xF0\x9F\x92\xA1"),
            "Lumi\xC3\xA8re 50\xC2\xB0 \xE2\x82\xAC \xF0\x9F\x92\xA1");
  EXPECT_EQ(headerText("Lumi\xE8re 50\xB0"), "Lumi\xC3\xA8re 50\xC2\xB0");
  // A lead byte with no continuation, a lone continuation byte, an overlong '/' and a surrogate.
  EXPECT_EQ(headerText("\xC3"), "\xC3\x83");
  EXPECT_EQ(headerText("\xA9 \xC3\xA9"), "\xC2\xA9 \xC3\xA9");
  EXPECT_EQ(headerText("\xC0\xAF"), "\xC3\x80\xC2\xAF");
  EXPECT_TRUE(isValidUtf8(headerText("\xED\xA0\x80")));
  EXPECT_FALSE(isValidUtf8("\xED\xA0\x80"));
  EXPECT_EQ(headerText("a\tb\x7F" "c\xC2\x85"), "a b c ");
}

TEST(HeaderText, TheCutFallsBetweenCharacters) {
  std::string raw;
  for (int k = 0; k < 300; ++k) raw += "\xE8";  // è in Latin-1: two bytes each in UTF-8
  const std::string text = headerText(raw);
  EXPECT_EQ(text.size(), 400u);
  EXPECT_TRUE(isValidUtf8(text));
  EXPECT_EQ(headerText("\xC3\xA8\xC3\xA8", 1), "\xC3\xA8");
}

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string headerValue(const photometry::PhotometricData& d, const std::string& key) {
  for (const auto& [k, v] : d.header)
    if (k == key) return v;
  ADD_FAILURE() << "no header " << key;
  return {};
}

TEST(HeaderText, Latin1IesAndEulumdatHeadersReadAsUtf8) {
  const std::string ies = replaceOnce(
      readText(test::testData() / "photometry/ies/lm63-1995_relative_photometry_with_multiplier.ies"),
      "[TEST] Photometry test file", "[TEST] Lumi\xE8re 50\xB0 \x80 \x96 na\xEFve");
  const auto d = photometry::parseIes(ies, "latin1.ies");
  EXPECT_EQ(headerValue(d.data(), "TEST"), "Lumi\xC3\xA8re 50\xC2\xB0 \xE2\x82\xAC \xE2\x80\x93 na\xC3\xAFve");

  std::string ldt = readText(test::testData() / "photometry/ldt/multiple_lamp_sets.ldt");
  ldt = "Soci\xE9t\xE9 \xC9" "clairage" + ldt.substr(ldt.find_first_of("\r\n"));
  const auto e = photometry::parseEulumdat(ldt, "latin1.ldt");
  EXPECT_EQ(headerValue(e.data(), "company"), "Soci\xC3\xA9t\xC3\xA9 \xC3\x89" "clairage");
  for (const auto* data : {&d.data(), &e.data()})
    for (const auto& [key, value] : data->header) EXPECT_TRUE(isValidUtf8(key) && isValidUtf8(value)) << key;
}

}  // namespace
}  // namespace rad
