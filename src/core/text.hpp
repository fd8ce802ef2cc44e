#pragma once
// Text from the user as messages echo it: control characters (a NUL, an
// escape, a newline) written as escapes, so that a message is one line that
// shows what was given and cannot drive the terminal, and very long text cut
// to its start with its length said.
#include <cstddef>
#include <string>
#include <string_view>

namespace strata {

// \0, \t, \n, \r and \xNN for the other control characters and DEL, a
// backslash as \\; at most `max` characters of `s` shown, then "... (N
// bytes)". Bytes of 0x80 and above pass, so UTF-8 names read as written.
std::string printable(std::string_view s, std::size_t max = 80);

}  // namespace strata
