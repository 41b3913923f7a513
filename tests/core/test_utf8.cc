// UTF-8 validation in front of the TOML readers (core/utf8.h).
#include "fbd/core/utf8.h"

#include <gtest/gtest.h>

#include <string>

#include "fbd/core/error.h"

namespace fbd {
namespace {

TEST(Utf8, AcceptsWellFormedTextAndFindsTheFirstBadByte) {
  EXPECT_EQ(find_invalid_utf8(""), std::string::npos);
  EXPECT_EQ(find_invalid_utf8("name = 'métal' # 深度 \xF0\x9F\x8E\xAF"), std::string::npos);
  EXPECT_EQ(find_invalid_utf8("ab\xDB\xDB"), 2u);        // lead byte without a continuation
  EXPECT_EQ(find_invalid_utf8("abc\xC3"), 3u);           // cut at the end
  EXPECT_EQ(find_invalid_utf8("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(find_invalid_utf8("x\xE0\x80\xAF"), 1u);     // overlong, three bytes
  EXPECT_EQ(find_invalid_utf8("xy\xED\xA0\x80"), 2u);    // a UTF-16 surrogate
  EXPECT_EQ(find_invalid_utf8("\xF4\x90\x80\x80"), 0u);  // past U+10FFFF
  EXPECT_EQ(find_invalid_utf8("\xE2\x82"), 0u);          // cut three-byte sequence
  EXPECT_EQ(find_invalid_utf8("ok\x80"), 2u);            // a stray continuation byte
}

TEST(Utf8, RequireNamesTheSubjectAndTheByte) {
  EXPECT_NO_THROW(require_utf8("a = 1\n", "rig.toml", "TOML"));
  try {
    require_utf8("a = '\xDB'\n", "rig.toml", "TOML");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(std::string(e.what()), "rig.toml: not UTF-8 text (byte 5); TOML files are UTF-8");
  }
}

}  // namespace
}  // namespace fbd
