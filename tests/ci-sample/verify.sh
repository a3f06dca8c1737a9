#!/bin/sh
# Verifies this project's scenes against POV-Ray 3.7 and Mitsuba 3 and holds the results
# against the stored baseline: exit 0 when every check holds, 1 when one fails or got
# worse than the baseline, 2 when texfrac, a peer or a scene file is missing or bad.
# Run from the project's root; TEXFRAC names the texfrac binary (default: on PATH).
set -eu
TEXFRAC=${TEXFRAC:-texfrac}
"$TEXFRAC" verify scenes --povray --mitsuba \
  --baseline baseline \
  --report target/texfrac-verify \
  --junit target/texfrac-verify/junit.xml
