#!/usr/bin/env bash
# The fuzz guard: the libFuzzer target of config reading (tests/fuzz/),
# built with clang in build-asan/ under ASan and UBSan, run for a fixed time
# on a corpus seeded from the project's configs, with a dictionary of the
# config reader's keys and names.
#
#   scripts/fuzz.sh [SECONDS]    default 90 (STRATA_FUZZ_SECONDS)
#
# A crash, a sanitizer report, a leak, an input slower than 10 s or an
# uncaught exception stops it with status 1 and leaves the input in
# build-asan/fuzz/artifacts/. Keep it as a regression case: copy it into
# tests/fuzz/regressions/ (the config_fuzz_regressions test replays that
# folder in every build), then fix the bug.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_TO_RUN="${1:-${STRATA_FUZZ_SECONDS:-90}}"
scripts/sanitize.sh --configure
cmake --build build-asan -j"$(nproc)" --target strata_config_fuzz

WORK=build-asan/fuzz
mkdir -p "$WORK/corpus" "$WORK/artifacts"
rm -rf "$WORK/seeds"
python3 tests/fuzz/seeds.py "$WORK/seeds"
cp tests/fuzz/regressions/* "$WORK/seeds/" 2> /dev/null || true
python3 tests/fuzz/make_dict.py > "$WORK/config.dict"

. tests/sanitize/options.sh
# New inputs go to corpus/ (kept between local runs); the seeds are read
# only. One process: CI has two cores.
build-asan/tests/fuzz/strata_config_fuzz -max_total_time="$SECONDS_TO_RUN" -timeout=10 \
  -rss_limit_mb=2048 -max_len=16384 -dict="$WORK/config.dict" \
  -artifact_prefix="$WORK/artifacts/" -print_final_stats=1 "$WORK/corpus" "$WORK/seeds"
