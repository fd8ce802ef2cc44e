# Writes OUT: a C++ file holding each kernel (DIR/*.cl) and data table
# (DATA/*.txt) as a string, keyed by its file name. Raw string literals keep
# the text byte for byte.
file(GLOB FILES ${DIR}/*.cl ${DATA}/*.txt)
list(SORT FILES)
set(body "// Generated from kernels/*.cl and data/*.txt by cmake/embed_kernels.cmake. Do not edit.\n")
string(APPEND body "#include <map>\n#include <string>\n#include <string_view>\n\n")
string(APPEND body "namespace strata::detail {\nconst std::map<std::string, std::string_view>& embedded_kernels() {\n")
string(APPEND body "  static const std::map<std::string, std::string_view> k = {\n")
foreach(f ${FILES})
  get_filename_component(name ${f} NAME)
  file(READ ${f} text)
  string(APPEND body "    {\"${name}\", R\"STRATA_CL(${text})STRATA_CL\"},\n")
endforeach()
string(APPEND body "  };\n  return k;\n}\n}  // namespace strata::detail\n")
file(WRITE ${OUT}.tmp "${body}")
file(RENAME ${OUT}.tmp ${OUT})
