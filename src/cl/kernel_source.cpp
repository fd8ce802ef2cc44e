#include "cl/kernel_source.hpp"

#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

namespace strata {

namespace detail {
const std::map<std::string, std::string_view>& embedded_kernels();
}

std::string_view kernel_file(const std::string& name) {
  const auto& k = detail::embedded_kernels();
  auto it = k.find(name);
  if (it == k.end()) throw std::logic_error("no embedded kernel named " + name);
  return it->second;
}

std::string quoted_path(const std::string& file) {
  std::string q = "\"";
  for (char c : file) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string line_directive(int line, const std::string& file) {
  return "#line " + std::to_string(line) + " " + quoted_path(file) + "\n";
}

std::string kernel_text(const std::string& name) {
  return line_directive(1, name) + std::string(kernel_file(name)) + "\n";
}

int vector_width(Precision p) { return p == Precision::Single ? 16 : 8; }

std::string build_options() {
  // -cl-mad-enable lets the compiler fuse multiply-adds; no finite-math
  // flags, since the kernel must see NaN and Inf to count them.
  return "-cl-std=CL1.2 -cl-mad-enable";
}

}  // namespace strata
