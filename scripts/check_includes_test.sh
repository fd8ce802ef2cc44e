#!/usr/bin/env bash
# Self-test of scripts/check_includes.py: small throwaway trees in a temp
# dir, one clean and one per kind of problem; the script must pass the first
# and fail each of the others with the expected line.
set -euo pipefail
check="$(cd "$(dirname "$0")" && pwd)/check_includes.py"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# A clean tree in $1: public header, core, cl (the only one with OpenCL),
# integrate and run stacked in order, and a test with a header beside it.
clean_tree() {
  mkdir -p "$1"/{include/strata,src/core,src/cl,src/integrate,src/run,tests}
  printf '#pragma once\n' >"$1/include/strata/job.hpp"
  printf '#pragma once\n#include "strata/job.hpp"\n' >"$1/src/core/moments.hpp"
  printf '#pragma once\n#include <CL/opencl.hpp>\n#include "core/moments.hpp"\n' >"$1/src/cl/device.hpp"
  printf '#pragma once\n#include "cl/device.hpp"\n' >"$1/src/integrate/integrator.hpp"
  printf '#pragma once\n#include "integrate/integrator.hpp"\n' >"$1/src/run/run.hpp"
  printf '#include "run/run.hpp"\n' >"$1/src/run/run.cpp"
  printf '#pragma once\n' >"$1/tests/support.hpp"
  printf '#include "support.hpp"\n#include "run/run.hpp"\n' >"$1/tests/run_test.cpp"
}

failures=0
# expect NAME STATUS PATTERN: the script on tree $tmp/NAME exits STATUS and prints PATTERN.
expect() {
  local out status=0
  out="$(python3 "$check" "$tmp/$1" 2>&1)" || status=$?
  if [ "$status" -ne "$2" ] || ! grep -qF -- "$3" <<<"$out"; then
    echo "check_includes_test: $1: wanted exit $2 and \"$3\", got exit $status:" >&2
    echo "$out" >&2
    failures=$((failures + 1))
  fi
}

clean_tree "$tmp/clean"
expect clean 0 "includes: 8 files, no cycles"

clean_tree "$tmp/cycle"  # integrate reaches back up into run
printf '#include "run/run.hpp"\n' >"$tmp/cycle/src/integrate/integrator.cpp"
expect cycle 1 "cycle between folders of src/: integrate -> run -> integrate"

clean_tree "$tmp/cl_core"  # core includes OpenCL itself
printf '#pragma once\n#include <CL/cl.h>\n' >"$tmp/cl_core/src/core/queue.hpp"
expect cl_core 1 "src/core/queue.hpp:2: <CL/cl.h>: OpenCL is kept out"

clean_tree "$tmp/cl_through"  # core reaches OpenCL through a cl header
printf '#pragma once\n#include "cl/device.hpp"\n' >"$tmp/cl_through/src/core/queue.hpp"
expect cl_through 1 "src/core/queue.hpp:2: \"cl/device.hpp\": reaches OpenCL (src/cl/device.hpp:2 <CL/opencl.hpp>)"

clean_tree "$tmp/public"  # a public header includes an internal one
printf '#pragma once\n#include "core/moments.hpp"\n' >"$tmp/public/include/strata/job.hpp"
expect public 1 "include/strata/job.hpp:2: \"core/moments.hpp\": a public header includes an internal one"

clean_tree "$tmp/missing"
printf '#include "run/gone.hpp"\n' >>"$tmp/missing/src/run/run.cpp"
expect missing 1 "src/run/run.cpp:2: \"run/gone.hpp\": no such project header"

if [ "$failures" -ne 0 ]; then
  echo "check_includes_test: $failures case(s) failed" >&2
  exit 1
fi
echo "check_includes_test: 6 cases passed"
