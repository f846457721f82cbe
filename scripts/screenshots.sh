#!/usr/bin/env bash
# Regenerates screenshots/ from the real Rerun viewer (docs/cli.md, "Recordings").
#
# Needs: the release binary (cargo test --release --no-run builds it),
# `rerun` 0.36.3 on PATH (pip install rerun-sdk==0.36.3 pillow) and a Vulkan
# software renderer (apt-get install -y mesa-vulkan-drivers). The viewer is
# asked for its screenshot over gRPC once its start-up notifications have
# faded (tools/viewer_screenshot.py; SETTLE=seconds to wait, default 10).
# Usage:
#   scripts/screenshots.sh            # every scene
#   scripts/screenshots.sh helix      # only shots whose name starts with "helix"
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=target/release/biofilm
OUT=screenshots
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
only=${1:-}

# name | preset | steps | log-every | extra flags
SHOTS=(
  "twisted_shaft|twisted_shaft|4000|400|"
  "helix_onset|helix_tube|8000|2000|"
  "helix_coarsening|helix_tube|20000|5000|"
  "helix_wrapped|helix_tube|160000|20000|"
  "helix_3x_wrapped|helix_tube_3x|90000|10000|"
  "helix_3x_plectoneme|helix_tube_3x|200000|20000|"
  "helix_3x_end|helix_tube_3x|400000|40000|"
  "cells_disc|cells_disc|14|2|"
  "cells_fig8|cells_fig8|6|1|"
  "wrinkles_uniform|wrinkles_uniform|1000|250|"
  "wrinkles_corona|wrinkles_corona|1500|500|"
  "wrinkles_growth|wrinkles_growth|4000|1000|"
  "wrinkles_growth_large|wrinkles_growth_large|4400|1100|"
  "wrinkles_growth_fig9|wrinkles_growth_fig9|6400|100|"
  "corner_flow|corner_flow|13000|1000|"
  "corner_flow_overdamped|corner_flow_overdamped|11800|1000|"
  "swelling_disc|swelling_disc|3000|500|"
  "swelling_corona|swelling_corona|3000|500|"
)

for shot in "${SHOTS[@]}"; do
  IFS='|' read -r name preset steps every extra <<<"$shot"
  [[ -n "$only" && "$name" != "$only"* ]] && continue
  rrd="$TMP/$name.rrd"
  # shellcheck disable=SC2086
  "$BIN" run "$preset" --headless --steps "$steps" --log-every "$every" --open-at end \
    --save "$rrd" --force $extra
  tools/viewer_screenshot.py "$rrd" "$OUT/$name.png" --settle "${SETTLE:-10}"
  echo "wrote $OUT/$name.png"
done
