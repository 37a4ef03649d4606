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

# Declared: the identifier before the first '(' on each AMB_API line.
for h in "$inc"/ambler/*.h; do
	grep -n 'AMB_API' "$h" | grep -v '#define' | while IFS= read -r line; do
		name=$(printf '%s\n' "$line" |
			sed -n 's/^[0-9]*:.*AMB_API[^(]*[^A-Za-z0-9_(]\([A-Za-z_][A-Za-z0-9_]*\)[[:space:]]*(.*/\1/p')
		if [ -z "$name" ]; then
			echo "$h:${line%%:*}: cannot read the function name of an AMB_API declaration" >&2
			echo "$h" >"$tmp/unreadable"
		else
			echo "$name"
		fi
	done
done | sort -u >"$tmp/declared"
[ ! -e "$tmp/unreadable" ] || exit 1

# Exported: every defined dynamic symbol, but the sanitizers' own and the
# markers the linker adds to every shared object.
nm -D --defined-only "$lib" | awk '{ print $NF }' |
	grep -Ev '^(_init|_fini|_edata|_end|__bss_start|__(a|ub|l|t)san_.*|__odr_asan.*|__sancov.*)$' |
	sort -u >"$tmp/exported"

status=0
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
