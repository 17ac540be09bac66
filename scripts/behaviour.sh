#!/usr/bin/env bash
# Records what corral computes on the shipped scenarios, so that a refactoring can be shown
# to change nothing: `record` runs a binary over a fixed set of commands and seeds and
# keeps every output; `compare` says whether two records agree, timing fields aside.
#
#   scripts/behaviour.sh record DIR [BIN]     (BIN default: target/release/corral)
#   scripts/behaviour.sh compare DIR_A DIR_B  (exit 0 identical, 1 different)
#
# What is recorded, for scenarios/paper.toml, ring.toml and vessel.toml:
# - `eval` on every state file of scenarios/states/ that belongs to the scenario, for the
#   exact, paper and mutant-alpha2 controllers and both potentials;
# - `simulate` (trajectory.csv, summary.json) with the scenario's own options;
# - `certify` with properties/paper.toml and seed 1 for the paper scenario (exact and
#   paper controllers, both potentials, both collision-pair options where the run is
#   short) and the ring (exact, both potentials); for the vessel the pointwise claims only
#   (its trajectory runs take minutes); report.json, report.md and every witness, then
#   `replay` of every witness;
# - `residuals` on the paper scenario and `compare` of the planted bug.
# The time limits of the specs are far above what these runs take, so no limit cuts a
# search and the reports are deterministic.
set -euo pipefail
cd "$(dirname "$0")/.."

record() {
  local out=${1:?usage: scripts/behaviour.sh record DIR [BIN]} bin=${2:-target/release/corral}
  rm -rf "$out"
  mkdir -p "$out"
  local vspec="$out/vessel-pointwise.toml"
  # top-level keys go before the first table
  { printf '%s\n' 'skip = ["collision_avoidance", "collision_pair_avoidance", "connectivity", "region_convergence", "bounded_estimates", "lyapunov_along_runs"]'
    sed -e 's/^time_limit = .*/time_limit = 1000.0/' properties/paper.toml; } > "$vspec"
  for s in paper ring vessel; do
    for st in scenarios/states/"$s"-*.json; do
      for c in exact paper mutant-alpha2; do
        for p in paper smooth; do
          "$bin" eval --scenario "scenarios/$s.toml" --state "$st" --controller "$c" --potentials "$p" \
            > "$out/eval-$(basename "$st" .json)-$c-$p.json" 2>&1 || echo "exit $?" >> "$out/eval-$(basename "$st" .json)-$c-$p.json"
        done
      done
    done
    "$bin" simulate --scenario "scenarios/$s.toml" --out "$out/simulate-$s" > /dev/null
  done
  local rows=(paper:exact:paper:neighbors paper:exact:paper:sensed paper:exact:smooth:neighbors
    paper:exact:smooth:sensed paper:paper:paper:neighbors paper:mutant-alpha2:smooth:neighbors
    ring:exact:paper:neighbors ring:exact:smooth:neighbors vessel:exact:smooth:neighbors vessel:paper:smooth:neighbors)
  for row in "${rows[@]}"; do
    IFS=: read -r s c p k <<<"$row"
    local spec=properties/paper.toml
    [ "$s" = vessel ] && spec=$vspec
    local dir="$out/certify-$s-$c-$p-$k"
    "$bin" certify --scenario "scenarios/$s.toml" --properties "$spec" --controller "$c" --potentials "$p" \
      --collision-pairs "$k" --seed 1 --out "$dir" > "$dir.stdout" 2>/dev/null || echo "exit $?" >> "$dir.stdout"
    # a search the wall clock cut is not reproducible: such a record compares nothing
    if grep -q '"time_limit_cut": true' "$dir/report.json" 2>/dev/null; then
      echo "error: $dir: a time limit cut a search, so this record is not reproducible" >&2
      exit 1
    fi
    for w in "$dir"/counterexamples/*.json; do
      [ -e "$w" ] || continue
      "$bin" replay "$w" > "$w.replay" 2>&1 || echo "exit $?" >> "$w.replay"
    done
  done
  "$bin" residuals --scenario scenarios/paper.toml --samples 200 --seed 3 > "$out/residuals-paper.md"
  "$bin" compare --scenario scenarios/paper.toml --controller mutant-alpha2 --potentials smooth \
    --property lyapunov_identity --seeds 3 --budget 50 > "$out/compare-mutant.md"
  rm -f "$vspec"
}

# JSON with timing fields removed (and a manifest's size and checksum of summary.json, the
# file that holds one) and a witness's embedded scenario parsed, pretty-printed with sorted
# keys; other files as they are.
normalise() {
  python3 - "$1" <<'PY'
import json, sys
path = sys.argv[1]
try:
    data = json.load(open(path))
except Exception:
    sys.stdout.write(open(path, errors="replace").read())
    sys.exit(0)
import tomllib
def strip(v):
    if isinstance(v, dict):
        out = {}
        for k, x in v.items():
            if k in ("wall_seconds", "elapsed_seconds"):
                continue
            if k in ("bytes", "fnv1a64") and v.get("path") == "summary.json":
                continue
            if k == "scenario_source":
                # a witness's scenario compared as data (comments and layout aside), with
                # the witness's options applied as replay applies them
                x = tomllib.loads(x)
                x.setdefault("options", {}).update(v.get("options", {}))
            out[k] = strip(x)
        return out
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
json.dump(strip(data), sys.stdout, indent=1, sort_keys=True)
PY
}

compare() {
  local a=${1:?usage: scripts/behaviour.sh compare DIR_A DIR_B} b=${2:?usage: scripts/behaviour.sh compare DIR_A DIR_B}
  local files=0 diffs=0
  while IFS= read -r rel; do
    files=$((files + 1))
    if [ ! -e "$b/$rel" ]; then
      echo "only in $a: $rel"
      diffs=$((diffs + 1))
      continue
    fi
    case "$rel" in
      *.png | *.svg) continue ;;
    esac
    if ! diff -q <(normalise "$a/$rel") <(normalise "$b/$rel") > /dev/null; then
      echo "differs: $rel"
      diff <(normalise "$a/$rel") <(normalise "$b/$rel") | head -20 || true
      diffs=$((diffs + 1))
    fi
  done < <(cd "$a" && find . -type f | sort)
  while IFS= read -r rel; do
    [ -e "$a/$rel" ] || { echo "only in $b: $rel"; diffs=$((diffs + 1)); }
  done < <(cd "$b" && find . -type f | sort)
  echo "$files files compared (figures by presence only), $diffs differ"
  [ "$diffs" -eq 0 ]
}

case "${1:-}" in
  record) shift; record "$@" ;;
  compare) shift; compare "$@" ;;
  *) echo "usage: scripts/behaviour.sh record DIR [BIN] | compare DIR_A DIR_B" >&2; exit 2 ;;
esac
