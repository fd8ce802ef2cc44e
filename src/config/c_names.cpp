#include "config/c_names.hpp"

#include <algorithm>
#include <array>
#include <string>

namespace strata::cfg {
namespace {

// C99 and OpenCL C keywords, address space and access qualifiers.
constexpr std::string_view kKeywords[] = {
    "auto",       "break",         "case",       "char",
    "const",      "continue",      "default",    "do",
    "double",     "else",          "enum",       "extern",
    "float",      "for",           "goto",       "if",
    "inline",     "int",           "long",       "register",
    "restrict",   "return",        "short",      "signed",
    "sizeof",     "static",        "struct",     "switch",
    "typedef",    "union",         "unsigned",   "void",
    "volatile",   "while",         "_Bool",      "_Complex",
    "_Imaginary", "__global",      "global",     "__local",
    "local",      "__constant",    "constant",   "__private",
    "private",    "__generic",     "generic",    "__kernel",
    "kernel",     "__read_only",   "read_only",  "__write_only",
    "write_only", "__read_write",  "read_write", "uniform",
    "pipe",       "__attribute__", "true",       "false",
    "NULL"};

// Scalar and other built-in types; vector types are the scalars' names
// with 2, 3, 4, 8 or 16 after them.
constexpr std::string_view kScalarTypes[] = {"bool",   "char", "uchar", "short",   "ushort",
                                             "int",    "uint", "long",  "ulong",   "float",
                                             "double", "half", "quad",  "complex", "imaginary"};
constexpr std::string_view kTypes[] = {"size_t",
                                       "ptrdiff_t",
                                       "intptr_t",
                                       "uintptr_t",
                                       "image1d_t",
                                       "image1d_array_t",
                                       "image1d_buffer_t",
                                       "image2d_t",
                                       "image2d_array_t",
                                       "image2d_depth_t",
                                       "image2d_array_depth_t",
                                       "image2d_msaa_t",
                                       "image2d_array_msaa_t",
                                       "image2d_msaa_depth_t",
                                       "image2d_array_msaa_depth_t",
                                       "image3d_t",
                                       "sampler_t",
                                       "event_t",
                                       "queue_t",
                                       "ndrange_t",
                                       "clk_event_t",
                                       "reserve_id_t",
                                       "cl_mem_fence_flags",
                                       "memory_order",
                                       "memory_scope",
                                       "atomic_flag",
                                       "kernel_enqueue_flags_t",
                                       "clk_profiling_info"};

// Built-in functions by name (6.13 of the 2.0 specification).
constexpr std::string_view kFunctions[] = {
    // math
    "acos", "acosh", "acospi", "asin", "asinh", "asinpi", "atan", "atan2", "atanh", "atanpi",
    "atan2pi", "cbrt", "ceil", "copysign", "cos", "cosh", "cospi", "erfc", "erf", "exp", "exp2",
    "exp10", "expm1", "fabs", "fdim", "floor", "fma", "fmax", "fmin", "fmod", "fract", "frexp",
    "hypot", "ilogb", "ldexp", "lgamma", "lgamma_r", "log", "log2", "log10", "log1p", "logb", "mad",
    "maxmag", "minmag", "modf", "nan", "nextafter", "pow", "pown", "powr", "remainder", "remquo",
    "rint", "rootn", "round", "rsqrt", "sin", "sincos", "sinh", "sinpi", "sqrt", "tan", "tanh",
    "tanpi", "tgamma", "trunc",
    // integer
    "abs", "abs_diff", "add_sat", "hadd", "rhadd", "clamp", "clz", "ctz", "mad_hi", "mad_sat",
    "max", "min", "mul_hi", "rotate", "sub_sat", "upsample", "popcount", "mad24", "mul24",
    // common and geometric
    "degrees", "mix", "radians", "step", "smoothstep", "sign", "cross", "dot", "distance", "length",
    "normalize", "fast_distance", "fast_length", "fast_normalize",
    // relational
    "isequal", "isnotequal", "isgreater", "isgreaterequal", "isless", "islessequal",
    "islessgreater", "isfinite", "isinf", "isnan", "isnormal", "isordered", "isunordered",
    "signbit", "any", "all", "bitselect", "select",
    // synchronization, fences, address spaces, copies
    "barrier", "work_group_barrier", "mem_fence", "read_mem_fence", "write_mem_fence", "to_global",
    "to_local", "to_private", "async_work_group_copy", "async_work_group_strided_copy",
    "wait_group_events", "prefetch",
    // miscellaneous
    "shuffle", "shuffle2", "vec_step", "printf",
    // pipes, enqueue, events
    "read_pipe", "write_pipe", "reserve_read_pipe", "reserve_write_pipe", "commit_read_pipe",
    "commit_write_pipe", "is_valid_reserve_id", "enqueue_kernel", "enqueue_marker", "retain_event",
    "release_event", "create_user_event", "set_user_event_status", "capture_event_profiling_info",
    "is_valid_event", "ndrange_1D", "ndrange_2D", "ndrange_3D"};

// The half_ and native_ math functions: the names after the prefix.
constexpr std::string_view kFastMath[] = {"cos",   "divide", "exp",   "exp2", "exp10",
                                          "log",   "log2",   "log10", "powr", "recip",
                                          "rsqrt", "sin",    "sqrt",  "tan"};
// The work-item, image, pipe and kernel queries, and the OpenCL 1.0 atom_
// functions.
constexpr std::string_view kQueries[] = {"get_work_dim",
                                         "get_global_size",
                                         "get_global_id",
                                         "get_local_size",
                                         "get_local_id",
                                         "get_num_groups",
                                         "get_group_id",
                                         "get_global_offset",
                                         "get_enqueued_local_size",
                                         "get_global_linear_id",
                                         "get_local_linear_id",
                                         "get_sub_group_size",
                                         "get_max_sub_group_size",
                                         "get_num_sub_groups",
                                         "get_enqueued_num_sub_groups",
                                         "get_sub_group_id",
                                         "get_sub_group_local_id",
                                         "get_image_width",
                                         "get_image_height",
                                         "get_image_depth",
                                         "get_image_channel_data_type",
                                         "get_image_channel_order",
                                         "get_image_dim",
                                         "get_image_array_size",
                                         "get_image_num_samples",
                                         "get_image_num_mip_levels",
                                         "get_fence",
                                         "get_default_queue",
                                         "get_pipe_num_packets",
                                         "get_pipe_max_packets",
                                         "get_kernel_work_group_size",
                                         "get_kernel_preferred_work_group_size_multiple",
                                         "get_kernel_sub_group_count_for_ndrange",
                                         "get_kernel_max_sub_group_size_for_ndrange",
                                         "atom_add",
                                         "atom_sub",
                                         "atom_xchg",
                                         "atom_inc",
                                         "atom_dec",
                                         "atom_cmpxchg",
                                         "atom_min",
                                         "atom_max",
                                         "atom_and",
                                         "atom_or",
                                         "atom_xor"};
// Families of built-ins by how their names begin: the conversions, the
// loads and stores, the atomics, the work-group and sub-group functions, the
// image reads and writes, the memory orders and scopes.
constexpr std::string_view kFunctionPrefixes[] = {
    "convert_",   "vload",      "vstore",      "atomic_",       "work_group_",
    "sub_group_", "read_image", "write_image", "memory_order_", "memory_scope_"};

// Macros (6.12, 6.13.2): math constants (each also with _F and _H after it),
// limits, and the families FLT_, DBL_, HALF_, CLK_, CL_.
constexpr std::string_view kMathConstants[] = {
    "M_E",    "M_LOG2E", "M_LOG10E", "M_LN2",      "M_LN10",  "M_PI",     "M_PI_2",
    "M_PI_4", "M_1_PI",  "M_2_PI",   "M_2_SQRTPI", "M_SQRT2", "M_SQRT1_2"};
constexpr std::string_view kMacros[] = {"MAXFLOAT",
                                        "HUGE_VALF",
                                        "HUGE_VAL",
                                        "INFINITY",
                                        "NAN",
                                        "CHAR_BIT",
                                        "CHAR_MAX",
                                        "CHAR_MIN",
                                        "INT_MAX",
                                        "INT_MIN",
                                        "LONG_MAX",
                                        "LONG_MIN",
                                        "SCHAR_MAX",
                                        "SCHAR_MIN",
                                        "SHRT_MAX",
                                        "SHRT_MIN",
                                        "UCHAR_MAX",
                                        "USHRT_MAX",
                                        "UINT_MAX",
                                        "ULONG_MAX",
                                        "FP_ILOGB0",
                                        "FP_ILOGBNAN",
                                        "FP_FAST_FMA",
                                        "FP_FAST_FMAF",
                                        "FP_FAST_FMA_HALF",
                                        "ATOMIC_VAR_INIT",
                                        "ATOMIC_FLAG_INIT",
                                        "CLK_NULL_EVENT",
                                        "CLK_NULL_QUEUE",
                                        "CLK_NULL_RESERVE_ID"};
constexpr std::string_view kMacroPrefixes[] = {"FLT_", "DBL_", "HALF_", "CLK_", "CL_"};

// What strata defines around the integrand: the point, its dimension and
// the precision's type.
constexpr std::string_view kStrataNames[] = {"x", "DIMS", "real"};

template <std::size_t N>
bool in(const std::string_view (&list)[N], std::string_view name) {
  return std::find(std::begin(list), std::end(list), name) != std::end(list);
}

template <std::size_t N>
bool begins_with_one(const std::string_view (&list)[N], std::string_view name) {
  return std::any_of(std::begin(list), std::end(list),
                     [&](std::string_view p) { return name.substr(0, p.size()) == p; });
}

// A scalar type's name, alone or with a vector width (float4) or a matrix
// shape (float4x4, reserved) after it.
bool is_type_name(std::string_view name) {
  for (std::string_view t : kScalarTypes) {
    if (name.substr(0, t.size()) != t) continue;
    const std::string_view rest = name.substr(t.size());
    if (rest.empty()) return true;
    const std::string r(rest);
    for (const char* n : {"2", "3", "4", "8", "16"}) {
      if (r == n) return true;
      for (const char* m : {"2", "3", "4", "8", "16"})
        if (r == std::string(n) + "x" + m) return true;
    }
  }
  return in(kTypes, name) || (name.substr(0, 7) == "atomic_" && name.size() > 9 &&
                              name.substr(name.size() - 2) == "_t");
}

bool is_math_constant(std::string_view name) {
  for (std::string_view m : kMathConstants)
    if (name == m || (name.size() == m.size() + 2 && name.substr(0, m.size()) == m &&
                      (name.substr(m.size()) == "_F" || name.substr(m.size()) == "_H")))
      return true;
  return false;
}

}  // namespace

bool is_c_type(std::string_view name) {
  return is_type_name(name) || name == "real" || name == "unsigned" || name == "signed" ||
         name == "const" || name == "volatile" || name == "void";
}

const char* taken_name(std::string_view name) {
  if (in(kStrataNames, name) || name.substr(0, 7) == "strata_" || name.substr(0, 7) == "STRATA_")
    return "a name strata defines around the integrand";
  if (in(kKeywords, name)) return "a C or OpenCL C keyword";
  if (is_type_name(name)) return "an OpenCL C type";
  if (in(kMacros, name) || is_math_constant(name) || begins_with_one(kMacroPrefixes, name))
    return "an OpenCL C macro";
  for (std::string_view p : {std::string_view("half_"), std::string_view("native_")})
    if (name.substr(0, p.size()) == p && in(kFastMath, name.substr(p.size())))
      return "an OpenCL C built-in function";
  if (in(kFunctions, name) || in(kQueries, name) || begins_with_one(kFunctionPrefixes, name))
    return "an OpenCL C built-in function";
  if (name.substr(0, 3) == "as_" && is_type_name(name.substr(3)))
    return "an OpenCL C built-in function";
  if (name.substr(0, 2) == "__" ||
      (name.size() > 1 && name[0] == '_' && name[1] >= 'A' && name[1] <= 'Z'))
    return "a name C reserves to the compiler";
  return nullptr;
}

}  // namespace strata::cfg
