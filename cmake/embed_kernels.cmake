# Writes OUT: a C++ file holding each kernel file (DIR/**/*.cl and *.h, keyed
# by its path relative to DIR, e.g. "common/philox.cl") and data table
# (DATA/*.txt, keyed by its file name) as a string. Raw string literals keep
# the text byte for byte.
file(GLOB_RECURSE KERNELS RELATIVE ${DIR} ${DIR}/*.cl ${DIR}/*.h)
file(GLOB TABLES ${DATA}/*.txt)
list(SORT KERNELS)
list(SORT TABLES)
set(body "// Generated from kernels/ and data/*.txt by cmake/embed_kernels.cmake. Do not edit.\n")
string(APPEND body "#include <map>\n#include <string>\n#include <string_view>\n\n")
string(APPEND body "namespace strata::detail {\nconst std::map<std::string, std::string_view>& embedded_kernels() {\n")
string(APPEND body "  static const std::map<std::string, std::string_view> k = {\n")
foreach(name ${KERNELS})
  file(READ ${DIR}/${name} text)
  string(APPEND body "    {\"${name}\", R\"STRATA_CL(${text})STRATA_CL\"},\n")
endforeach()
foreach(f ${TABLES})
  get_filename_component(name ${f} NAME)
  file(READ ${f} text)
  string(APPEND body "    {\"${name}\", R\"STRATA_CL(${text})STRATA_CL\"},\n")
endforeach()
string(APPEND body "  };\n  return k;\n}\n}  // namespace strata::detail\n")
file(WRITE ${OUT}.tmp "${body}")
file(RENAME ${OUT}.tmp ${OUT})
