#!/usr/bin/env bash
# Runs `corral certify` for every scenario / controller / potentials / collision-pairs
# combination of README's verdict table and prints the table's rows (Markdown).
# Usage: scripts/certify-matrix.sh OUTDIR [ROWS...]   a row is scenario:controller:potentials:pairs
# The vessel rows use properties/vessel-trajectories.toml (4 simulated runs: each vessel
# simulation takes about a minute).
set -euo pipefail
out=${1:?usage: scripts/certify-matrix.sh OUTDIR [scenario:controller:potentials:pairs ...]}
shift
rows=("$@")
if [ ${#rows[@]} -eq 0 ]; then
  for c in exact paper; do for p in paper smooth; do for k in neighbors sensed; do
    rows+=("paper:$c:$p:$k"); done; done; done
  for c in exact paper; do for p in paper smooth; do rows+=("vessel:$c:$p:neighbors"); done; done
  for p in paper smooth; do rows+=("ring:exact:$p:neighbors"); done
fi
cargo build --release --quiet
bin=target/release/corral
for row in "${rows[@]}"; do
  IFS=: read -r s c p k <<<"$row"
  dir="$out/$s-$c-$p-$k"
  spec=properties/paper.toml
  [ "$s" = vessel ] && spec=properties/vessel-trajectories.toml
  start=$(date +%s)
  "$bin" certify --scenario "scenarios/$s.toml" --properties "$spec" --controller "$c" --potentials "$p" \
    --collision-pairs "$k" --out "$dir" >/dev/null || [ $? -eq 1 ]
  secs=$(( $(date +%s) - start ))
  python3 - "$dir/report.json" "$secs" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
cells = []
for p in r["properties"]:
    w = p["worst"]
    cells.append("%s (%d, %s)" % (p["status"].replace("_", " "), p["checked"], "–" if w is None else "%.2e" % w))
print("| %s | %s | %s (%s) | %s | %s |" % (r["scenario"], r["controller"], r["potentials"], r["collision_pairs"], " | ".join(cells), sys.argv[2]))
PY
done
