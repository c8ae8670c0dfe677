#pragma once
// Untrusted text (a key, a value, a path from the command line or a file)
// quoted in a one-line message: every byte that is not printable ASCII is
// escaped, so a message is never cut at a NUL byte, never spans lines and
// never writes control sequences to the terminal.
//
//   printable("a\0b\n\xff")  ->  a\x00b\n\xff     (the text, shown here unquoted)
//
// \n, \r and \t keep their C names; every other byte below 0x20 and every
// byte from 0x7f up is \xNN (lower-case hex): UTF-8 text is shown as its
// bytes. A backslash is kept as it is, so the result is its own printable()
// (escaping twice, at the throw and again where the message is printed,
// changes nothing) at the price of "\x00" in the input reading like a NUL.
// Start-up and error paths only.

#include <cstddef>
#include <string>
#include <string_view>

namespace tgboa::core {

// What a message quotes of one user-supplied word (a key, a value): longer
// text is cut there and ends in "...".
inline constexpr std::size_t kQuoteMaxBytes = 64;

// The escaped text; with max_bytes, at most that many bytes of the input,
// then "..." if it was longer.
[[nodiscard]] std::string printable(std::string_view text, std::size_t max_bytes = std::string_view::npos);

}  // namespace tgboa::core
