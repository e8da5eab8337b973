// Text from an input file made safe for a terminal or a report: control characters become `\xHH`.
#pragma once

#include <string>
#include <string_view>

namespace latctl::config {

// Returns `text` with every C0 control character (0x00..0x1f), DEL (0x7f) and UTF-8-encoded C1 control
// (U+0080..U+009F, bytes C2 80..C2 9F) written as `\xHH` (lower-case hex of each byte), so a name such as
// "car\x1b[2J" cannot clear the screen, move the cursor or forge a line of output. With `keep_newlines`, '\n' and
// '\t' pass (multi-line error messages). Everything else, other UTF-8 included, is unchanged.
[[nodiscard]] std::string printable(std::string_view text, bool keep_newlines = false);

}  // namespace latctl::config
