#include "integrate/integrate_source.hpp"

#include <cstdio>
#include <sstream>

#include "cl/kernel_source.hpp"
#include "config/c_text.hpp"

namespace strata {

// The public enums carry the kernels' numbers: checked here, where the
// numbers go into the kernels' source.
static_assert(static_cast<int>(Sampler::Plain) == STRATA_SAMPLER_PLAIN);
static_assert(static_cast<int>(Sampler::Stratified) == STRATA_SAMPLER_STRATIFIED);
static_assert(static_cast<int>(Sampler::Latin) == STRATA_SAMPLER_LATIN);
static_assert(static_cast<int>(Sampler::Sobol) == STRATA_SAMPLER_SOBOL);
static_assert(static_cast<int>(Sampler::Vegas) == STRATA_SAMPLER_VEGAS);
static_assert(static_cast<int>(Domain::Box) == STRATA_DOMAIN_BOX);
static_assert(static_cast<int>(Domain::Hemisphere) == STRATA_DOMAIN_HEMISPHERE);
static_assert(static_cast<int>(Domain::Sphere) == STRATA_DOMAIN_SPHERE);
static_assert(static_cast<int>(Domain::Simplex) == STRATA_DOMAIN_SIMPLEX);
static_assert(static_cast<int>(Importance::Method::None) == STRATA_IMPORTANCE_NONE);
static_assert(static_cast<int>(Importance::Method::Cosine) == STRATA_IMPORTANCE_COSINE);
static_assert(static_cast<int>(Importance::Method::InverseCdf) == STRATA_IMPORTANCE_INVERSE_CDF);
static_assert(static_cast<int>(Importance::Method::Rejection) == STRATA_IMPORTANCE_REJECTION);
static_assert(static_cast<int>(Importance::Method::Tabulated) == STRATA_IMPORTANCE_TABULATED);
bool integrand_is_body(std::string_view text) {
  return cfg::has_word(cfg::scan_c_text(text), "return");
}

namespace {

// A double literal that reads back to the same value.
std::string exponent_literal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// An embedded kernel file behind a #line naming it, so that compiler messages
// point into the file.
void append_file(std::ostringstream& s, const std::string& name) { s << kernel_text(name); }

// The integrand's text behind a #line for its first line and another before
// each line that is not on the file line after the one before (a TOML escape
// or line-ending backslash moved it), where a directive may stand.
void append_integrand(std::ostringstream& s, const Integral& in, const std::string& file, int line,
                      const std::string& pad, bool positions) {
  s << "#line " << line << " " << file << "\n" << pad;
  const std::vector<int>& lines = in.integrand_lines;
  if (!positions || lines.empty()) {
    s << in.integrand;
    return;
  }
  const cfg::CText code = cfg::scan_c_text(in.integrand);
  std::size_t from = 0;
  for (std::size_t k = 0; from <= in.integrand.size(); ++k) {
    const std::size_t nl = std::min(in.integrand.find('\n', from), in.integrand.size());
    if (k > 0 && k < lines.size() && k < code.clean_start.size() && code.clean_start[k] &&
        lines[k] != lines[k - 1] + 1)
      s << "#line " << lines[k] << " " << file << "\n";
    s << std::string_view(in.integrand).substr(from, nl - from);
    if (nl < in.integrand.size()) s << "\n";
    from = nl + 1;
  }
}

}  // namespace

std::string integrate_source(const Job& job, int width, bool positions) {
  std::ostringstream s;
  // A grid's rows of reals, one per point, in global memory: a constant
  // buffer (64 KiB on many GPUs, 512 KiB on PoCL's CPU device) would cap
  // its points.
  if (!job.integral().grid.empty()) s << "#define STRATA_REALS_SPACE __global const\n";
  append_file(s, "common/shared.h");
  s << "#line 1 \"<strata prelude>\"\n"
    << "#define STRATA_WIDTH " << width << "\n"
    << "#define STRATA_DOUBLE " << (job.integral().precision == Precision::Double ? 1 : 0) << "\n"
    << "#define DIMS " << job.integral().dims << "\n"
    << "#define STRATA_UDIMS " << job.point_dims() << "\n"
    << "#define STRATA_DOMAIN " << static_cast<int>(job.integral().domain) << "\n"
    << "#define STRATA_IMPORTANCE " << static_cast<int>(job.integral().importance.method) << "\n"
    << "#define STRATA_COS_EXPONENT " << exponent_literal(job.integral().importance.exponent)
    << "\n"
    << "#define STRATA_REJECTION_MAX " << exponent_literal(job.integral().importance.max) << "\n"
    << "#define STRATA_SAMPLER " << static_cast<int>(job.sampler) << "\n"
    << "#define STRATA_UNIT_BOX " << (job.unit_box() ? 1 : 0) << "\n"
    << "#define STRATA_COMPONENTS " << job.integral().components << "\n"
    << "#define STRATA_CROSS " << (integrate_cross(job) ? 1 : 0) << "\n";
  append_file(s, "common/lanes.cl");
  append_file(s, "common/philox.cl");
  append_file(s, "common/uniforms.cl");
  append_file(s, "common/moments.cl");
  append_file(s, "common/warps.cl");
  // The user's code, with the job's parameters as constants of the
  // function: their values come from a buffer (see job_data), so jobs that
  // differ only in values share one program.
  auto params = [&] {
    int reals = 2 * job.integral().dims, ints = 0;
    for (const auto& p : job.integral().params) {
      if (p.is_integer)
        s << "  const " << (p.integer == static_cast<int>(p.integer) ? "int " : "long ") << p.name
          << " = strata_ints[" << ints++ << "];\n";
      else
        s << "  const strata_scalar " << p.name << " = strata_reals[" << reals++ << "];\n";
    }
  };
  const std::string args =
      "STRATA_REALS_SPACE strata_scalar* strata_reals, __constant long* strata_ints";
  if (job.integral().importance.method == Importance::Method::InverseCdf) {
    // The user's density and its inverse CDF, per axis: a function of axis
    // strata_d and of t (the pdf) or u (the inverse CDF).
    const auto& imp = job.integral().importance;
    auto function = [&](const char* name, const char* var, const std::vector<std::string>& exprs,
                        const std::vector<int>& lines) {
      s << "#line 1 \"<strata prelude>\"\n"
        << "STRATA_INLINE real " << name << "(const int strata_d, const real " << var << ", "
        << args << ") {\n";
      params();
      for (std::size_t i = 0; i < exprs.size(); ++i) {
        const int line = positions && i < lines.size() ? std::max(lines[i], 1) : 1;
        const std::string file =
            quoted_path(positions && !job.file.empty() ? job.file : std::string("<importance>"));
        s << (i + 1 < exprs.size() ? "  if (strata_d == " + std::to_string(i) + ") " : "  ")
          << "return (\n#line " << line << " " << file << "\n"
          << exprs[i] << "\n);\n";
      }
      s << "}\n";
    };
    function("strata_pdf", "t", imp.pdf, imp.pdf_lines);
    function("strata_icdf", "u", imp.inverse_cdf, imp.inverse_cdf_lines);
  }
  if (job.integral().importance.method == Importance::Method::Rejection) {
    // The user's density of the point x, for rejection.
    const int line = positions && !job.integral().importance.pdf_lines.empty()
                         ? std::max(job.integral().importance.pdf_lines[0], 1)
                         : 1;
    const std::string file =
        quoted_path(positions && !job.file.empty() ? job.file : std::string("<importance>"));
    s << "#line 1 \"<strata prelude>\"\n"
      << "STRATA_INLINE real strata_pdf_x(const real* x, " << args << ") {\n";
    params();
    s << "  return (\n#line " << line << " " << file << "\n"
      << job.integral().importance.pdf[0] << "\n);\n}\n";
  }
  const bool vector = job.integral().components > 1;
  s << "#line 1 \"<strata prelude>\"\n"
    << (vector ? "STRATA_INLINE void strata_integrand_k(const real* x, real* out, "
               : "STRATA_INLINE real strata_integrand(const real* x, ")
    << args << ") {\n";
  params();
  // Positions: the #line of the config, with the first line padded to the
  // integrand's column, so compiler messages point into the file. Left out
  // of the builds that succeed, so that the same integrand at another line
  // or in another file is the same program.
  const int line = positions ? std::max(job.integral().integrand_line, 1) : 1;
  const std::string file =
      quoted_path(positions && !job.file.empty() ? job.file : std::string("<integrand>"));
  const std::string pad(
      positions ? static_cast<std::size_t>(std::max(job.integral().integrand_column - 1, 0)) : 0,
      ' ');
  if (vector || integrand_is_body(job.integral().integrand)) {
    append_integrand(s, job.integral(), file, line, pad, positions);
    s << "\n}\n";
  } else {
    s << "  return (\n";
    append_integrand(s, job.integral(), file, line, pad, positions);
    s << "\n);\n}\n";
  }
  append_file(s, "integrate/job.cl");
  // One entry point: a vegas job never launches strata_integrate, so its
  // program need not build it.
  append_file(s, job.sampler == Sampler::Vegas ? "integrate/vegas.cl" : "integrate/integrate.cl");
  return s.str();
}

bool integrate_cross(const Job& job) {
  return job.integral().components > 1 && job.integral().covariance &&
         job.sampler == Sampler::Plain;
}

std::size_t moments_per_chunk(const Job& job) {
  const std::size_t k = static_cast<std::size_t>(job.integral().components);
  return 2 * k + (integrate_cross(job) ? k * (k - 1) / 2 : 0);
}

std::size_t reals_per_point(const Job& job) {
  std::size_t n = 2 * static_cast<std::size_t>(job.integral().dims);
  for (const auto& p : job.integral().params) n += p.is_integer ? 0 : 1;
  return n;
}

JobData job_data(const Job& job) {
  JobData d;
  for (int i = 0; i < job.integral().dims; ++i) d.reals.push_back(job.integral().lower[i]);
  for (int i = 0; i < job.integral().dims; ++i)
    d.reals.push_back(job.integral().upper[i] - job.integral().lower[i]);
  for (const auto& p : job.integral().params) {
    if (p.is_integer)
      d.ints.push_back(p.integer);
    else
      d.reals.push_back(p.real);
  }
  d.ints.push_back(0);  // never empty: OpenCL has no zero-sized buffers
  const Grid& g = job.integral().grid;
  if (g.empty()) return d;
  // Where each grid parameter sits in a row: among the real parameters, in
  // name order, after the bounds.
  std::vector<std::size_t> at;
  for (const std::string& name : g.names) {
    std::size_t k = 2 * static_cast<std::size_t>(job.integral().dims);
    for (const auto& p : job.integral().params) {
      if (p.name == name) break;
      if (!p.is_integer) ++k;
    }
    at.push_back(k);
  }
  const std::vector<double> row = d.reals;
  d.reals.clear();
  d.reals.reserve(row.size() * g.size());
  for (const auto& point : g.points) {
    const std::size_t start = d.reals.size();
    d.reals.insert(d.reals.end(), row.begin(), row.end());
    for (std::size_t i = 0; i < at.size(); ++i) d.reals[start + at[i]] = point[i];
  }
  return d;
}

}  // namespace strata
