#!/usr/bin/env bash
# A live flight in the real window under Xvfb, with a real drag: the app
# plans map 1, Fly live is clicked, and at about 21 s of flight obstacle 1 is
# dragged with the mouse (xdotool) onto the path 5 s ahead of the vehicle.
# The screenshot shows the vehicle flying the replanned reference around it;
# at the end Save live flight writes maps/my_map-live.toml, which
# `quadplan fly --replan --scenario` replays.
#
#   bash tests/live_drag_screenshot.sh [BINARY] [OUT.png]
#
# The pixels (the Fly live button, obstacle 1's centre and the drop point)
# are for the default 1400x900 window and map 1's default camera; the drop
# point is where a drag in the view plane puts obstacle 1 on the plan's
# reference at 27 s. Needs: xvfb, xauth, imagemagick, xdotool,
# mesa-vulkan-drivers.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/quadplan}
out=${2:-assets/screenshot-live-replan.png}
[[ -x $bin ]] || cargo build --release
log=$(mktemp)
xvfb-run -a -s "-screen 0 1400x900x24" bash -c "
  set -e
  '$bin' app --autoplan --tab tracking > '$log' 2>&1 &
  pid=\$!
  sleep 9                                  # plan (500 iterations, paced) and its flight
  xdotool mousemove 93 504 click 1         # Fly live
  sleep 5                                  # about 20 s of flight at 4x
  xdotool mousemove 847 270 sleep 0.05 mousedown 1
  for i in \$(seq 1 20); do
    xdotool mousemove \$((847 + 56 * i / 20)) \$((270 + 156 * i / 20)) sleep 0.02
  done
  xdotool sleep 0.05 mouseup 1 mousemove 1300 700
  sleep 2.5
  import -window root '$out.tmp.png'
  sleep 16                                 # to the end of the flight
  xdotool mousemove 75 642 click 1         # Save live flight
  sleep 1
  kill \$pid
"
mv "$out.tmp.png" "$out"
echo "wrote $out"
