#pragma once
// Text that names things: what may go into JSON, a page or a table.
#include <string>

namespace saga {

// Whether `s` is UTF-8 text without control characters (what a name written into JSON, a page or a
// table may hold: JSON has no bytes that are not UTF-8).
inline bool is_printable_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7F) return false;
    if (c < 0x80) { ++i; continue; }
    const int n = c >= 0xF0 && c <= 0xF4 ? 3 : c >= 0xE0 ? (c <= 0xEF ? 2 : -1) : c >= 0xC2 && c <= 0xDF ? 1 : -1;
    if (n < 0 || i + static_cast<size_t>(n) >= s.size()) return false;
    unsigned cp = c & (0x3Fu >> n);
    for (int k = 1; k <= n; ++k) {
      const auto t = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
      if ((t & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (t & 0x3F);
    }
    // Overlong forms, UTF-16 surrogates and code points beyond U+10FFFF are not UTF-8; C1 controls
    // (U+0080-U+009F) are control characters.
    if ((n == 1 && cp < 0xA0) || (n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += static_cast<size_t>(n) + 1;
  }
  return true;
}

}  // namespace saga
