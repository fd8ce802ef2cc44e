#pragma once
// The user's OpenCL C text (an integrand, an importance expression) as the
// compiler's first phases see it, for the checks the config reader makes
// before any build: trigraphs replaced, line splices (backslash-newline)
// joined, comments made one space each and the contents of string and
// character literals dropped. What is left is code only, so a word found in
// it is a token of the program and a '#' at a line's start is a directive.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace strata::cfg {

struct CText {
  std::string code;       // as described above; '\n' ends each logical line
  std::vector<int> line;  // per character of code, its 0-based line in the text
  // Per line of the text: whether a directive may be put before it, that
  // is, it starts outside any comment and the line before does not end in a
  // splice.
  std::vector<bool> clean_start;
};

CText scan_c_text(std::string_view text);

// Whether `word` is an identifier token of the code.
bool has_word(const CText& t, std::string_view word);

// A directive or operator that would read a file of the host: #include,
// #include_next, #import, #embed (spelt with '#', '%:' or '??='), or
// __has_include, __has_include_next, __has_embed. Its 0-based line in the
// text and what it is.
struct FileDirective {
  int line = 0;
  std::string what;
};
std::optional<FileDirective> find_file_directive(const CText& t);

// The longest run of prefix operators (! ~ - + * & and casts such as
// (real)) before one operand. The OpenCL compiler's parser recurses once per
// prefix operator and overflows its stack on a few thousand of them in a row.
int longest_prefix_run(const CText& t);

// Whether the code is empty but for white space.
bool is_blank(const CText& t);

}  // namespace strata::cfg
