#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (leak checking included): configures
# build-asan with GILNAV_SANITIZE=ON, builds the library, the CLI and the tests, and runs ctest. The CLI the
# tests start is the sanitized one too, so its findings fail the test that ran it.
#
# GILNAV_TEST_QUICK=1 makes the few long simulator tests run their smaller variant (shorter simulated spans,
# bounds measured for that variant; see test/test_util.hpp quick()): under ASan the full 2 h PPP acceptance
# test alone takes about 24 minutes. Extra arguments go to ctest (e.g. -R EsbcReplay).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${GILNAV_JOBS:-$(nproc)}"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGILNAV_SANITIZE=ON -DGILNAV_BUILD_BENCH=OFF
cmake --build build-asan -j"$jobs" --target gilnav_tests gilnav_cli
export GILNAV_TEST_QUICK=1
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 3000 "$@"
