// UTF-8 checks for text that comes from files: everything isoink draws (cairo) or writes into a
// report (JSON) must be valid UTF-8.
#pragma once

#include <string>
#include <string_view>

namespace isoink {

// Whether `text` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_utf8(std::string_view text);

// Each byte as the Latin-1 (ISO 8859-1) code point of that value, in UTF-8.
std::string latin1_to_utf8(std::string_view text);

// `text` if it is UTF-8, else its Latin-1 reading: what undeclared 8-bit text most often is.
std::string utf8_or_latin1(std::string_view text);

}  // namespace isoink
