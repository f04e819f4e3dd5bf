#!/usr/bin/env bash
# Opens the real window under Xvfb (software Vulkan), waits for it to draw, and
# takes a screenshot of the screen with ImageMagick's `import`.
#
#   bash tests/window_screenshot.sh [BINARY] [OUT.png] [WAIT_S]
#
# BINARY defaults to target/release/quadplan (built first when missing), OUT
# to assets/screenshot-window.png; QUADPLAN_APP_ARGS adds arguments (e.g.
# "app --autoplan" to show a plan being flown). Needs: xvfb, xauth, imagemagick,
# mesa-vulkan-drivers. Fails when the window does not come up, when the app
# exits early, or when the screenshot is blank.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/quadplan}
out=${2:-assets/screenshot-window.png}
wait_s=${3:-8}
[[ -x $bin ]] || cargo build --release
log=$(mktemp)
tmp="$out.tmp.png"
rm -f "$tmp"
# The app runs in the background of one Xvfb session; the screenshot is taken there too.
xvfb-run -a -s "-screen 0 1400x900x24" bash -c "
  '$bin' ${QUADPLAN_APP_ARGS:-} > '$log' 2>&1 &
  pid=\$!
  sleep $wait_s
  if ! kill -0 \$pid 2>/dev/null; then echo 'the app exited early:' >&2; cat '$log' >&2; exit 1; fi
  import -window root '$tmp'
  kill \$pid
  wait \$pid 2>/dev/null || true
"
# A blank (single-colour) screen means nothing was drawn.
colors=$(convert "$tmp" -format '%k' info:)
if ((colors < 50)); then
  echo "screenshot has only $colors colours: the window did not draw" >&2
  cat "$log" >&2
  rm -f "$tmp"
  exit 1
fi
mv "$tmp" "$out"
echo "wrote $out ($colors colours)"
