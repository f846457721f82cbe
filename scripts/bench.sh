#!/usr/bin/env bash
# One command, one table: runs every kernel's benchmark and the peer codes
# that are installed (numpy for the plate step, scikit-image for TV), then
# writes docs/benchmarks.md from criterion's estimates and the peers' JSON
# (tools/bench_table.py). Long: about 15 minutes on the 2-core machines.
# Run it on a quiet machine; ratios are only meaningful within one run.
# Usage:
#   scripts/bench.sh              # everything
#   QUICK=1 scripts/bench.sh      # cells at 64² … 256² only, fewer peer repeats
set -euo pipefail
cd "$(dirname "$0")/.."
PEERS=target/bench-peers
mkdir -p "$PEERS"
rm -f "$PEERS"/*.jsonl
repeats=${REPEATS:-9}
sizes=64,128,256,512
if [ -n "${QUICK:-}" ]; then repeats=3; sizes=64,128,256; fi

if python3 -c "import numpy" 2>/dev/null; then
    python3 tools/plate_numpy_bench.py --repeats "$repeats" | tee "$PEERS/numpy_plate.jsonl"
else
    echo "numpy not installed: no plate peer (pip install numpy)"
fi
if python3 -c "import skimage" 2>/dev/null; then
    python3 tools/skimage_bench.py --repeats "$repeats"
else
    echo "scikit-image not installed: no TV peer (pip install scikit-image)"
fi

cargo bench --bench rod -- rod_step
cargo bench --bench plate -- plate_step
CELLS_BENCH_SIZES=$sizes cargo bench --bench cells -- cells_step
cargo bench --bench denoise -- tv512
cargo bench --bench logging | tee "$PEERS/logging.md"

python3 tools/bench_table.py --criterion target/criterion --peers "$PEERS" \
    --skimage target/tv-bench/skimage.json --out docs/benchmarks.md
echo "wrote docs/benchmarks.md"
