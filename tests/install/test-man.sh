#!/bin/sh
# SPDX-License-Identifier: MIT
# Every command that `ambler help` lists, and every option and subcommand
# that `ambler --help` and `ambler COMMAND --help` mention, is in ambler(1):
# a command's options in its section "ambler COMMAND", options listed under
# a heading such as "Gait parameters:" in the section of that title, and
# options that every command has (--help) may be in the section OPTIONS.
#   test-man.sh AMBLER_BINARY ambler.1
set -eu
ambler=$1
page=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ -s "$page" ] || { echo "no man page $page" >&2; exit 1; }

# The page as text: no font changes, no escaped hyphens; section and
# subsection titles as "== TITLE".
sed -e 's/\\f[BIRP]//g' -e 's/\\-/-/g' -e 's/\\(em/-/g' \
	-e 's/^\.S[HS] *"\{0,1\}\([^"]*\)"\{0,1\}$/== \1/' "$page" >"$tmp/page"

# section TITLE: the text of that section or subsection, up to the next title.
section() {
	awk -v t="$1" '/^== / { inside = (toupper(substr($0, 4)) == toupper(t)); next }
		inside { print }' "$tmp/page"
}
# has FILE WORD: WORD occurs as a whole option or command name.
has() {
	grep -Eq -- "(^|[^A-Za-z0-9-])$2([^A-Za-z0-9-]|\$)" "$1"
}
# mentions: "GROUP OPTION" for each option of a help text; GROUP is "-" for
# the command's own, else the heading its options are listed under.
mentions() {
	awk '/^[A-Z][A-Za-z ]*:$/ { group = toupper(substr($0, 1, length($0) - 1)); gsub(/ /, "_", group); next }
		{
			line = $0
			while (match(line, /(^|[^A-Za-z0-9-])--[a-z][a-z0-9-]*/)) {
				opt = substr(line, RSTART, RLENGTH); sub(/^[^-]/, "", opt)
				print (group == "" ? "-" : group), opt
				line = substr(line, RSTART + RLENGTH)
			}
			if (match($0, /^[ \t]+-[A-Za-z]([, ]|$)/)) {
				opt = substr($0, RSTART, RLENGTH); gsub(/[ \t,]/, "", opt)
				print (group == "" ? "-" : group), opt
			}
		}' | sort -u
}

status=0
missing() {
	echo "$1 is not in ambler(1)${2:+ ($2)}" >&2
	status=1
}

"$ambler" help >"$tmp/help" || { echo "'$ambler help' failed" >&2; exit 1; }
awk '/^Commands:$/ { inside = 1; next } inside && /^$/ { exit }
	inside && /^  [a-z]/ { print $1 }' "$tmp/help" >"$tmp/commands"
[ -s "$tmp/commands" ] || { echo "'ambler help' lists no commands" >&2; exit 1; }

section "OPTIONS" >"$tmp/common"
section "NAME" >"$tmp/name"
has "$tmp/name" ambler || missing "the NAME section"
"$ambler" --help | mentions >"$tmp/opts"
while read -r group opt; do
	has "$tmp/page" "$opt" || missing "option $opt of ambler"
done <"$tmp/opts"

while read -r cmd; do
	section "ambler $cmd" >"$tmp/sec"
	if [ ! -s "$tmp/sec" ]; then
		missing "command $cmd" "no section 'ambler $cmd'"
		continue
	fi
	"$ambler" "$cmd" --help >"$tmp/cmdhelp" || { echo "'ambler $cmd --help' failed" >&2; status=1; continue; }
	# subcommands: lowercase words after "ambler CMD" in the usage lines
	sed -n "s/^\(usage:\)\{0,1\} *ambler $cmd \([a-z][a-z-]*\).*/\2/p" "$tmp/cmdhelp" | sort -u >"$tmp/subs"
	while read -r sub; do
		has "$tmp/sec" "$sub" || missing "subcommand '$cmd $sub'" "section 'ambler $cmd'"
	done <"$tmp/subs"
	mentions <"$tmp/cmdhelp" >"$tmp/opts"
	while read -r group opt; do
		if has "$tmp/common" "$opt"; then
			: # one of every command's options, described once
		elif [ "$group" = - ]; then
			has "$tmp/sec" "$opt" || missing "option $opt of ambler $cmd" "section 'ambler $cmd'"
		else
			[ -e "$tmp/group-$group" ] || section "$(echo "$group" | tr _ ' ')" >"$tmp/group-$group"
			has "$tmp/group-$group" "$opt" ||
				missing "option $opt of ambler $cmd" "section '$(echo "$group" | tr _ ' ')', as its --help lists it"
		fi
	done <"$tmp/opts"
	echo "$cmd: $(wc -l <"$tmp/opts") options, $(wc -l <"$tmp/subs") subcommands"
done <"$tmp/commands"
exit $status
