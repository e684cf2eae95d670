#!/usr/bin/env bash
# The HTML report in a real browser: html_report_fixture writes a small
# report, headless Chromium (Debian's chromium, no network: every host name
# fails to resolve) loads it from file://, dumps its DOM and takes a
# screenshot, and the fixture checks them: the 3D view drew (or, without
# three.js in THREE_DIR, the page says why it has none and how to add it),
# no error was logged, nothing was loaded from outside, the screenshot is not
# blank, and the HTML table equals results.md's. Exits 77 (ctest SKIP) when
# chromium is missing.
# Usage: html_report_test.sh FIXTURE THREE_DIR [OUT_DIR [REPORT_DIR]]
#   OUT_DIR is kept: screenshot, DOM, logs. With REPORT_DIR (a folder with
#   index.html and results.md, e.g. from excov-sim table), that report is
#   checked instead of the fixture's own.
set -u
FIXTURE=$1 THREE=$2 OUT=${3:-} REPORT=${4:-}
CHROMIUM=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROMIUM" ]; then
  echo "SKIP: chromium not found (Debian package chromium; scripts/deps.sh installs it)"; exit 77
fi
VIEW=3d
if [ ! -f "$THREE/build/three.module.js" ]; then
  echo "note: three.js not installed in $THREE: the page must say it has no 3D view (the 3D checks are left out)"; VIEW=no-3d
fi
export EXCOV_THREE_DIR=$THREE  # what the fixture writes with
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
if [ -n "$OUT" ]; then rm -rf "$OUT"; mkdir -p "$OUT"; D=$OUT; else D=$T/report; fi
if [ -n "$REPORT" ]; then
  mkdir -p "$D" && cp "$REPORT/index.html" "$REPORT/results.md" "$D/" || { echo "FAIL: no report in $REPORT"; exit 1; }
else
  "$FIXTURE" write "$D" || { echo "FAIL: the fixture could not write the report"; exit 1; }
fi
echo "page: $(stat -c %s "$D/index.html") bytes"

browse() {  # browse LOG ARGS...: chromium on the page, offline, with a time budget
  local log=$1; shift
  timeout 120 "$CHROMIUM" --headless=new --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
    --user-data-dir="$T/profile" --no-first-run --no-default-browser-check --disable-extensions \
    --disable-background-networking --disable-component-update --disable-sync \
    --host-resolver-rules='MAP * ~NOTFOUND' --window-size=1280,1000 --hide-scrollbars \
    --enable-logging=stderr --v=0 --virtual-time-budget=15000 "$@" "file://$D/index.html" 2> "$log"
}
browse "$D/dom.log" --dump-dom > "$D/dom.html"; rc=$?
[ "$rc" = 0 ] && [ -s "$D/dom.html" ] || { echo "FAIL: chromium --dump-dom exit $rc:"; tail -20 "$D/dom.log"; exit 1; }
browse "$D/shot.log" --screenshot="$D/screenshot.png"; rc=$?
[ "$rc" = 0 ] && [ -s "$D/screenshot.png" ] || { echo "FAIL: chromium --screenshot exit $rc:"; tail -20 "$D/shot.log"; exit 1; }

fails=0
# The page logs nothing to the console: any message chromium logged (its
# log does not say the level) or an uncaught exception fails, except the GL
# driver's performance note on reading pixels back, which software GL gives
# for every screenshot and canvas copy.
grep -hE 'CONSOLE|Uncaught' "$D/dom.log" "$D/shot.log" | grep -v 'GL Driver Message (OpenGL, Performance, .*GPU stall due to ReadPixels' > "$T/console"
if [ -s "$T/console" ]; then
  echo "FAIL: console messages:"; cat "$T/console"; fails=$((fails + 1))
else
  echo "ok: nothing in the console (chromium's log)"
fi
"$FIXTURE" check "$D" "$D/dom.html" "$D/screenshot.png" "$VIEW" || fails=$((fails + 1))
[ "$fails" = 0 ] && echo "ok: html_report_browser" || { echo "FAIL: html_report_browser ($fails)"; exit 1; }
