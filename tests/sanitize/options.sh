# The sanitizers' run-time settings for the guards (scripts/sanitize.sh,
# scripts/fuzz.sh); sourced, from the repository root.
#
# Every report is fatal, leaks included (LeakSanitizer runs at exit); the
# leaks of the OpenCL loader and driver, which strata cannot free, are
# suppressed by name in lsan.supp, next to this file, and nothing else is.
# A report exits 86, a status strata never uses, so that a cli test that
# expects a failing run (status 1 or 2) does not take a sanitizer's exit
# for it.
STRATA_SANITIZE_DIR="$(pwd)/tests/sanitize"
export ASAN_OPTIONS="exitcode=86:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1:abort_on_error=0"
export UBSAN_OPTIONS="exitcode=86:print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="exitcode=86:suppressions=${STRATA_SANITIZE_DIR}/lsan.supp:print_suppressions=0"
# Reports name source lines when a symbolizer is there.
for s in llvm-symbolizer-15 llvm-symbolizer; do
  if command -v "$s" > /dev/null; then
    ASAN_SYMBOLIZER_PATH="$(command -v "$s")"
    export ASAN_SYMBOLIZER_PATH
    break
  fi
done
