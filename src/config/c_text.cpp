#include "config/c_text.hpp"

#include "config/c_names.hpp"

#include <algorithm>
#include <array>
#include <cctype>

namespace strata::cfg {
namespace {

bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// C's trigraphs, ??= for # and so on (translation phase 1).
std::string replace_trigraphs(std::string_view s) {
  static constexpr std::array<std::pair<char, char>, 9> kMap = {{{'=', '#'},
                                                                 {'/', '\\'},
                                                                 {'\'', '^'},
                                                                 {'(', '['},
                                                                 {')', ']'},
                                                                 {'!', '|'},
                                                                 {'<', '{'},
                                                                 {'>', '}'},
                                                                 {'-', '~'}}};
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '?' && i + 2 < s.size() && s[i + 1] == '?') {
      bool hit = false;
      for (auto [from, to] : kMap)
        if (s[i + 2] == from) {
          out += to;
          i += 2;
          hit = true;
          break;
        }
      if (hit) continue;
    }
    out += s[i];
  }
  return out;
}

}  // namespace

CText scan_c_text(std::string_view raw) {
  const std::string s = replace_trigraphs(raw);
  CText t;
  std::size_t i = 0;
  int line = 0;
  t.clean_start.push_back(true);
  enum class State { Code, LineComment, BlockComment, String, Char } state = State::Code;
  // A splice: a backslash, perhaps a CR, then a newline. Skipped wherever it
  // is, as the compiler does before it sees tokens.
  auto splice_at = [&](std::size_t k) {
    if (k >= s.size() || s[k] != '\\') return std::size_t{0};
    std::size_t j = k + 1;
    if (j < s.size() && s[j] == '\r') ++j;
    return j < s.size() && s[j] == '\n' ? j + 1 - k : std::size_t{0};
  };
  auto peek = [&](std::size_t k) {
    while (std::size_t n = splice_at(k)) k += n;
    return k;
  };
  auto emit = [&](char c) {
    t.code += c;
    t.line.push_back(line);
  };
  while (i < s.size()) {
    if (std::size_t n = splice_at(i)) {
      i += n;
      ++line;
      t.clean_start.push_back(false);
      continue;
    }
    const char c = s[i];
    if (c == '\n') {
      if (state == State::LineComment || state == State::String || state == State::Char)
        state = State::Code;  // a literal ends at the line's end (the compiler reports it)
      if (state == State::Code) emit('\n');
      ++line;
      ++i;
      t.clean_start.push_back(state == State::Code);
      continue;
    }
    const std::size_t next = peek(i + 1);
    const char d = next < s.size() ? s[next] : '\0';
    switch (state) {
      case State::Code:
        if (c == '/' && d == '/') {
          emit(' ');
          state = State::LineComment;
          i = next + 1;
          continue;
        }
        if (c == '/' && d == '*') {
          emit(' ');
          state = State::BlockComment;
          i = next + 1;
          continue;
        }
        emit(c);
        if (c == '"') state = State::String;
        if (c == '\'') state = State::Char;
        break;
      case State::LineComment:
        break;
      case State::BlockComment:
        if (c == '*' && d == '/') {
          state = State::Code;
          i = next + 1;
          continue;
        }
        break;
      case State::String:
      case State::Char:
        if (c == '\\') {  // an escape: the next character is the literal's
          i = next + 1;
          continue;
        }
        if (c == (state == State::String ? '"' : '\'')) {
          emit(c);
          state = State::Code;
        }
        break;
    }
    ++i;
  }
  return t;
}

bool has_word(const CText& t, std::string_view word) {
  const std::string& s = t.code;
  for (std::size_t at = s.find(word); at != std::string::npos; at = s.find(word, at + 1)) {
    const bool starts = at == 0 || !ident_char(s[at - 1]);
    const bool ends = at + word.size() >= s.size() || !ident_char(s[at + word.size()]);
    if (starts && ends) return true;
  }
  return false;
}

std::optional<FileDirective> find_file_directive(const CText& t) {
  const std::string& s = t.code;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r'; };
  // Directives: '#' or the digraph '%:' first on a logical line.
  for (std::size_t at = 0; at < s.size();) {
    std::size_t k = at;
    while (k < s.size() && space(s[k])) ++k;
    std::size_t word = std::string::npos;
    if (k < s.size() && s[k] == '#')
      word = k + 1;
    else if (k + 1 < s.size() && s[k] == '%' && s[k + 1] == ':')
      word = k + 2;
    if (word != std::string::npos) {
      while (word < s.size() && space(s[word])) ++word;
      std::size_t end = word;
      while (end < s.size() && ident_char(s[end])) ++end;
      const std::string_view name(s.data() + word, end - word);
      for (const char* bad : {"include", "include_next", "import", "embed"})
        if (name == bad) return FileDirective{t.line[k], std::string(1, '#').append(name)};
    }
    const std::size_t nl = s.find('\n', at);
    at = nl == std::string::npos ? s.size() : nl + 1;
  }
  // Operators that look for a file from within an #if.
  for (const char* op : {"__has_include", "__has_include_next", "__has_embed"}) {
    const std::string_view w(op);
    for (std::size_t at = s.find(w); at != std::string::npos; at = s.find(w, at + 1))
      if ((at == 0 || !ident_char(s[at - 1])) &&
          (at + w.size() >= s.size() || !ident_char(s[at + w.size()])))
        return FileDirective{t.line[at], std::string(op)};
  }
  return std::nullopt;
}

int longest_prefix_run(const CText& t) {
  const std::string& s = t.code;
  auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  auto skip = [&](std::size_t k) {
    while (k < s.size() && space(s[k])) ++k;
    return k;
  };
  // (T) or (T T ...) where each word is part of a type's name: a cast.
  auto cast_end = [&](std::size_t open) -> std::size_t {
    std::size_t k = skip(open + 1);
    bool any = false;
    while (k < s.size() && ident_char(s[k])) {
      std::size_t e = k;
      while (e < s.size() && ident_char(s[e])) ++e;
      if (!is_c_type(std::string_view(s).substr(k, e - k))) return 0;
      any = true;
      k = skip(e);
    }
    while (k < s.size() && s[k] == '*') k = skip(k + 1);  // (real *)
    return any && k < s.size() && s[k] == ')' ? k + 1 : 0;
  };
  int run = 0, longest = 0;
  bool prefix = true;  // the next token begins an operand
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    if (space(c)) {
      ++i;
      continue;
    }
    if (ident_char(c) || c == '.') {
      // An operand: a name or a number (with the sign of an exponent).
      const bool number = std::isdigit(static_cast<unsigned char>(c)) || c == '.';
      auto exponent_sign = [&](std::size_t k) {
        return number && (s[k] == '+' || s[k] == '-') &&
               (s[k - 1] == 'e' || s[k - 1] == 'E' || s[k - 1] == 'p' || s[k - 1] == 'P');
      };
      ++i;
      while (i < s.size() && (ident_char(s[i]) || s[i] == '.' || exponent_sign(i))) ++i;
      run = 0;
      prefix = false;
      continue;
    }
    if (prefix && c == '(') {
      if (const std::size_t e = cast_end(i)) {
        longest = std::max(longest, ++run);
        i = e;
        continue;
      }
    }
    if (prefix && (c == '!' || c == '~' || c == '-' || c == '+' || c == '*' || c == '&'))
      longest = std::max(longest, ++run);
    prefix = !(c == ')' || c == ']' || c == '"' || c == '\'');
    if (!prefix) run = 0;
    ++i;
  }
  return longest;
}

bool is_blank(const CText& t) {
  return t.code.find_first_not_of(" \t\r\n\v\f") == std::string::npos;
}

}  // namespace strata::cfg
