#include "strata/kernel_source.hpp"

#include <cstdio>
#include <map>
#include <regex>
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

int vector_width(Precision p) { return p == Precision::Single ? 16 : 8; }

std::string build_options() {
  // -cl-mad-enable lets the compiler fuse multiply-adds; no finite-math
  // flags, since the kernel must see NaN and Inf to count them.
  return "-cl-std=CL1.2 -cl-mad-enable";
}

bool integrand_is_body(std::string_view text) {
  static const std::regex re("\\breturn\\b");
  return std::regex_search(text.begin(), text.end(), re);
}

namespace {

std::string literal(double v, Precision p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, p == Precision::Single ? "%.9g" : "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  if (p == Precision::Single) s += "f";
  return s;
}

// A #line path must be a C string literal.
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

}  // namespace

std::string integrate_source(const Job& job, int width) {
  std::ostringstream s;
  s << "#define STRATA_WIDTH " << width << "\n"
    << "#define STRATA_DOUBLE " << (job.precision == Precision::Double ? 1 : 0) << "\n"
    << "#define DIMS " << job.dims << "\n"
    << "#define STRATA_STREAM " << job.stream() << "u\n"
    << "#define STRATA_CHUNK " << kChunk << "\n"
    << "#define STRATA_STRATIFIED " << (job.sampler == Sampler::Stratified ? 1 : 0) << "\n"
    << "#define STRATA_UNIT_BOX " << (job.unit_box() ? 1 : 0) << "\n";
  s << "#line 1 \"lanes.cl\"\n" << kernel_file("lanes.cl") << "\n";
  s << "#line 1 \"philox.cl\"\n" << kernel_file("philox.cl") << "\n";
  s << "#line 1 \"<strata prelude>\"\n";
  if (!job.unit_box()) {
    s << "__constant strata_scalar strata_lower[DIMS] = {";
    for (int i = 0; i < job.dims; ++i) s << (i ? ", " : "") << literal(job.lower[i], job.precision);
    s << "};\n__constant strata_scalar strata_width[DIMS] = {";
    for (int i = 0; i < job.dims; ++i)
      s << (i ? ", " : "") << literal(job.upper[i] - job.lower[i], job.precision);
    s << "};\n";
  }
  for (const auto& p : job.params) {
    if (p.is_integer)
      s << "__constant " << (p.integer == static_cast<int>(p.integer) ? "int " : "long ") << p.name
        << " = " << p.integer << (p.integer == static_cast<int>(p.integer) ? "" : "L") << ";\n";
    else
      s << "__constant strata_scalar " << p.name << " = " << literal(p.real, job.precision)
        << ";\n";
  }
  // The user's code: pad its first line to the column it starts at, so
  // compiler columns match the file as well as lines.
  const std::string pad(static_cast<std::size_t>(std::max(job.integrand_column - 1, 0)), ' ');
  const std::string file = quoted(job.file.empty() ? "<integrand>" : job.file);
  const int line = std::max(job.integrand_line, 1);
  if (integrand_is_body(job.integrand)) {
    s << "STRATA_INLINE real strata_integrand(const real* x) {\n"
      << "#line " << line << " " << file << "\n"
      << pad << job.integrand << "\n}\n";
  } else {
    s << "STRATA_INLINE real strata_integrand(const real* x) {\n  return (\n"
      << "#line " << line << " " << file << "\n"
      << pad << job.integrand << "\n);\n}\n";
  }
  s << "#line 1 \"integrate.cl\"\n" << kernel_file("integrate.cl") << "\n";
  return s.str();
}

}  // namespace strata
