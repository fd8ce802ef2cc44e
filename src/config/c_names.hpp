#pragma once
// The names a config may not give to something that becomes a C name in
// the kernel (a parameter): C and OpenCL C keywords, OpenCL C's built-in
// types, functions and macros, the names strata defines around the
// integrand, and the names C reserves to the implementation. The lists are
// facts of the OpenCL C specification (version 2.0, section 6: "Data types",
// "Keywords", "Built-in functions", "Preprocessor directives and macros")
// and of the C99 standard (6.4.1 keywords, 7.1.3 reserved identifiers); they
// live in c_names.cpp alone.
#include <string_view>

namespace strata::cfg {

// What `name` already is ("an OpenCL C built-in function", ...), or nullptr
// when it is free for a parameter.
const char* taken_name(std::string_view name);

// Whether `name` is a type's name or part of one as a cast spells it
// (float4, real, unsigned, const).
bool is_c_type(std::string_view name);

}  // namespace strata::cfg
