#!/bin/sh
# SPDX-License-Identifier: MIT
# Install into a temporary DESTDIR, then build and run the example program
# of docs/api.md against the installed library only, as a user would:
#   test-install.sh pkg-config|cmake BUILD_DIR SOURCE_DIR PREFIX [CFLAGS]
# pkg-config: every installed header compiles on its own, the program links
#   with `pkg-config --cflags --libs ambler`, and with --static to the archive.
# cmake: a project with find_package(ambler) links ambler::ambler and
#   ambler::ambler_static.
# CFLAGS (the sanitizer build's -fsanitize=...) go to compiling and linking.
set -eu
mode=$1
build=$2
src=$3
prefix=$4
flags=${5:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
	echo "test-install ($mode): $*" >&2
	exit 1
}

DESTDIR=$tmp/root cmake --install "$build" >"$tmp/install.log" || {
	cat "$tmp/install.log" >&2
	fail "cmake --install failed"
}
root=$tmp/root$prefix
pc=$(find "$root" -name ambler.pc)
[ -n "$pc" ] || fail "no ambler.pc installed under $prefix"
libdir=$(dirname "$(dirname "$pc")")
for f in "$libdir/libambler.so" "$libdir/libambler.a" "$root/include/ambler/common.h" \
	"$root/share/ambler/motions"; do
	[ -e "$f" ] || fail "${f#"$tmp"/root} is not installed"
done
soname=$(readelf -d "$libdir/libambler.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ "$soname" = libambler.so.0 ] || fail "SONAME of libambler.so is '$soname', not libambler.so.0"

# the example program, exactly as docs/api.md shows it
awk '/<!-- example: walk.c -->/ { want = 1; next }
	want && /^```c$/ { inside = 1; next }
	inside && /^```$/ { exit }
	inside { print }' "$src/docs/api.md" >"$tmp/walk.c"
[ -s "$tmp/walk.c" ] || fail "no example program (<!-- example: walk.c -->) in docs/api.md"
motions=$root/share/ambler/motions
puppet=$src/config/horse.yaml

# Runs one build of the example; it must use the installed library.
run_walk() {
	exe=$1
	if ldd "$exe" | grep -q 'libambler\.so'; then
		where=$(ldd "$exe" | sed -n 's/.*libambler\.so\.0 => \([^ ]*\).*/\1/p')
		case $where in
		"$libdir"/*) ;;
		*) fail "$exe runs with libambler.so.0 from '$where', not the installed one" ;;
		esac
	fi
	out=$("$exe" "$motions" "$puppet") || fail "$exe $motions $puppet failed: $out"
	echo "$(basename "$exe"): $out"
	case $out in
	*" 0 faults"*) ;;
	*) fail "$exe: unexpected result: $out" ;;
	esac
}

case $mode in
pkg-config)
	# only ambler.pc in sight: it must not need the .pc files of its
	# dependencies, which a machine with only their runtime libraries lacks
	export PKG_CONFIG_LIBDIR="$libdir/pkgconfig"
	unset PKG_CONFIG_PATH || true
	cflags=$(pkg-config --cflags ambler) || fail "pkg-config --cflags ambler failed"
	libs=$(pkg-config --libs ambler) || fail "pkg-config --libs ambler failed"
	version=$(pkg-config --modversion ambler)
	[ -n "$version" ] || fail "ambler.pc has no version"
	for h in "$root"/include/ambler/*.h; do
		printf '#include <ambler/%s>\n' "$(basename "$h")" >"$tmp/one.c"
		# shellcheck disable=SC2086
		cc -std=c11 -Wall -Wextra -Wpedantic -Werror $cflags -fsyntax-only "$tmp/one.c" ||
			fail "installed header ambler/$(basename "$h") does not compile on its own"
	done
	# shellcheck disable=SC2086
	cc -std=c11 -Wall -Wextra -Werror $flags $cflags "$tmp/walk.c" -o "$tmp/walk" $libs $flags ||
		fail "the example of docs/api.md does not build with pkg-config"
	LD_LIBRARY_PATH=$libdir run_walk "$tmp/walk"
	# --static: the archive with the libraries ambler.pc declares it needs
	static=$(pkg-config --static --libs ambler | sed 's/-lambler\b/-l:libambler.a/')
	# shellcheck disable=SC2086
	cc -std=c11 $flags $cflags "$tmp/walk.c" -o "$tmp/walk-static" $static $flags ||
		fail "the example does not link with 'pkg-config --static --libs ambler': $static"
	ldd "$tmp/walk-static" | grep -q 'libambler\.so' && fail "walk-static needs libambler.so"
	run_walk "$tmp/walk-static"
	;;
cmake)
	mkdir "$tmp/proj"
	cp "$tmp/walk.c" "$tmp/proj/"
	cat >"$tmp/proj/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.16)
project(walk C)
find_package(ambler 0.1 REQUIRED)
add_executable(walk walk.c)
target_link_libraries(walk PRIVATE ambler::ambler)
add_executable(walk-static walk.c)
target_link_libraries(walk-static PRIVATE ambler::ambler_static)
CMAKE
	cmake -S "$tmp/proj" -B "$tmp/proj/build" -DCMAKE_PREFIX_PATH="$root" \
		-DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >"$tmp/cmake.log" 2>&1 || {
		cat "$tmp/cmake.log" >&2
		fail "find_package(ambler) failed"
	}
	cmake --build "$tmp/proj/build" >"$tmp/build.log" 2>&1 || {
		cat "$tmp/build.log" >&2
		fail "the example of docs/api.md does not build with find_package(ambler)"
	}
	ldd "$tmp/proj/build/walk-static" | grep -q 'libambler\.so' &&
		fail "walk-static (ambler::ambler_static) needs libambler.so"
	run_walk "$tmp/proj/build/walk"
	run_walk "$tmp/proj/build/walk-static"
	;;
*) fail "unknown mode $mode" ;;
esac
