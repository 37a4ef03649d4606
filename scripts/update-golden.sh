#!/bin/sh
# SPDX-License-Identifier: MIT
# Regenerate the golden recording in tests/golden/ (rows and events file)
# from the example puppet's show (config/horse.show) on the simulated bus.
# The golden test compares goals, present positions and events with it. Run
# this after a deliberate change of the motion library, the puppet or the
# loop (a new event kind too), and review the diff:
#   scripts/update-golden.sh [BUILD_DIR]
set -eu
cd "$(dirname "$0")/.."
build=${1:-build}
"$build/ambler" run config/horse.yaml $(cat config/horse.show) --no-realtime --quiet \
	--record tests/golden/horse-show.csv
"$build/ambler" check tests/golden/horse-show.csv --puppet config/horse.yaml
