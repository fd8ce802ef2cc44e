#pragma once
// Kernel text: the kernel files embedded at build time (by their path under
// kernels/), the #line directives that make compiler messages name them,
// and the options every strata program is built with.
#include <string>
#include <string_view>

#include "strata/job.hpp"

namespace strata {

// The text of an embedded kernel file, by its path under kernels/ (e.g.
// "common/philox.cl"), or of a data table by its name; throws if unknown.
std::string_view kernel_file(const std::string& name);
// The file behind a #line naming it.
std::string kernel_text(const std::string& name);
// A #line directive, and the C string literal a #line path must be.
std::string line_directive(int line, const std::string& file);
std::string quoted_path(const std::string& file);

// Lanes per work-item of a vector build: 16 (single) or 8 (double).
int vector_width(Precision p);
// Build options for every strata program.
std::string build_options();

}  // namespace strata
