#!/bin/sh
# SPDX-License-Identifier: MIT
# Install dependencies, then build and run every test: in a normal build and
# in an ASan+UBSan build, warnings as errors, and compile a Release build
# (the optimiser finds warnings the others do). Exits non-zero if any test fails.
#   scripts/run-tests.sh all       both builds (default)
#   scripts/run-tests.sh normal    normal build only
#   scripts/run-tests.sh sanitize  sanitizer build only
set -eu
cd "$(dirname "$0")/.."
mode=${1:-all}
scripts/install-deps.sh
run() {
	dir=$1
	shift
	scripts/build.sh "$dir" "$@"
	ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
}
case $mode in
all|normal) run build ;;
esac
case $mode in
all|sanitize)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
		run build-sanitize -DAMBLER_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug ;;
esac
case $mode in
all) scripts/build.sh build-release -DCMAKE_BUILD_TYPE=Release ;;
esac
echo "all tests passed ($mode)"
