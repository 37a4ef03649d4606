#!/bin/sh
# SPDX-License-Identifier: MIT
# The shared library exports exactly the functions the public headers
# declare AMB_API: nothing internal leaks, nothing declared is missing.
#   test-symbols.sh LIBAMBLER.so INCLUDE_DIR
set -eu
lib=$1
inc=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

status=0
# Declared: the identifier before the first '(' on each AMB_API line.
awk '/AMB_API/ && !/#define/ {
		decl = $0
		sub(/\(.*/, "", decl)
		sub(/[^A-Za-z0-9_]+$/, "", decl)
		n = split(decl, word, /[^A-Za-z0-9_]+/)
		if (index($0, "(") == 0 || n < 3) {
			print FILENAME ":" FNR ": cannot read the function name of an AMB_API declaration" > "/dev/stderr"
			bad = 1
		} else
			print word[n]
	}
	END { exit bad }' "$inc"/ambler/*.h >"$tmp/declarations" || status=1
sort -u "$tmp/declarations" >"$tmp/declared"

# Exported: every defined dynamic symbol, but the sanitizers' own and the
# markers the linker adds to every shared object.
nm -D --defined-only "$lib" | awk '{ print $NF }' |
	grep -Ev '^(_init|_fini|_edata|_end|__bss_start|__(a|ub|l|t)san_.*|__odr_asan.*|__sancov.*)$' |
	sort -u >"$tmp/exported"

comm -13 "$tmp/declared" "$tmp/exported" >"$tmp/extra"
comm -23 "$tmp/declared" "$tmp/exported" >"$tmp/missing"
while IFS= read -r s; do
	echo "$lib exports $s, which no public header declares AMB_API" >&2
	status=1
done <"$tmp/extra"
while IFS= read -r s; do
	echo "$s is declared AMB_API in $inc/ambler but $lib does not export it" >&2
	status=1
done <"$tmp/missing"
[ -s "$tmp/declared" ] || { echo "no AMB_API declaration found in $inc/ambler" >&2; status=1; }
[ $status -ne 0 ] || echo "$(wc -l <"$tmp/exported") symbols exported, each declared AMB_API"
exit $status
