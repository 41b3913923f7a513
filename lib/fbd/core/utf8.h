#pragma once
// UTF-8 validation for text formats that require it (TOML). toml11 3.7's own
// error path for a bad byte inside a string reads past its buffer, so the
// TOML readers check the whole text first (docs/reliability.md, "Fuzzing").
#include <cstddef>
#include <string>
#include <string_view>

namespace fbd {

// Offset of the first byte that does not start or continue a well-formed
// UTF-8 sequence (overlong forms, surrogates and code points past U+10FFFF
// included), or std::string::npos when the whole text is valid.
size_t find_invalid_utf8(std::string_view text);

// Throws fbd::Error (input) "<what>: not UTF-8 text (byte N); <format> files
// are UTF-8" when `text` is not valid UTF-8.
void require_utf8(std::string_view text, const std::string& what, const std::string& format);

}  // namespace fbd
