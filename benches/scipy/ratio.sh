#!/usr/bin/env bash
# Side-by-side ratio: our release binary's 104-cell frame-1 map on one thread against the SciPy
# reference (reference.py) timed in the same run, interleaved so machine load hits both.
#
#   benches/scipy/ratio.sh            # 3 rounds (default)
#   ROUNDS=5 PERIODS=300 benches/scipy/ratio.sh
#
# Needs: target/release/compactor (not rebuilt here) and a Python with numpy + scipy
# (PY, default /tmp/scipy-venv/bin/python: python3 -m venv /tmp/scipy-venv && pip install numpy scipy).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BIN="${BIN:-$ROOT/target/release/compactor}"
PY="${PY:-/tmp/scipy-venv/bin/python}"
ROUNDS="${ROUNDS:-3}"
PERIODS="${PERIODS:-200}"          # SciPy periods per representative cell per round
PROTOCOL_PERIODS="${PROTOCOL_PERIODS:-52600}"   # the issue's figure for the converged SciPy protocol
CELLS=("51 0" "30 2000")           # f (Hz), m_a (kg): double jump / continuous contact
WORK="$(mktemp -d /tmp/compactor-ratio.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT

now() { date +%s.%N; }
echo "date: $(date -Is)  host: $(uname -n)  cores: $(nproc)  load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "binary: $BIN ($(stat -c %y "$BIN" | cut -d. -f1))"
echo "python: $("$PY" -c 'import sys,numpy,scipy;print(sys.version.split()[0],"numpy",numpy.__version__,"scipy",scipy.__version__)')"

best_map=""
declare -A best_cell
for r in $(seq 1 "$ROUNDS"); do
  # (a) our map, one thread
  rm -rf "$WORK/map"
  t0=$(now)
  "$BIN" map --scenario frame1 --freq 20..70:2 --load 0,500,1000,2000 --threads 1 --out "$WORK/map" \
    > "$WORK/map.out" 2> "$WORK/map.err"
  t1=$(now)
  wall=$(echo "$t1 - $t0" | bc -l)
  printed=$(grep -o 'in [0-9.]* s' "$WORK/map.err" | head -1 || true)
  printf 'round %d  map: %.3f s wall (binary printed "%s")\n' "$r" "$wall" "$printed"
  if [ -z "$best_map" ] || (( $(echo "$wall < $best_map" | bc -l) )); then best_map=$wall; fi
  cp "$WORK/map/map.csv" "$WORK/map.csv"
  # (b) SciPy, the two representative cells
  for c in "${CELLS[@]}"; do
    set -- $c
    out=$("$PY" "$HERE/reference.py" --periods "$PERIODS" --freq "$1" --m-a "$2")
    ms=$(echo "$out" | awk '/^MS_PER_PERIOD/ {print $2}')
    echo "round $r  scipy: $(echo "$out" | head -1)"
    key="$1/$2"
    if [ -z "${best_cell[$key]:-}" ] || (( $(echo "$ms < ${best_cell[$key]}" | bc -l) )); then best_cell[$key]=$ms; fi
  done
done

args=()
for c in "${CELLS[@]}"; do set -- $c; args+=("$1/$2=${best_cell[$1/$2]}"); done
"$PY" - "$WORK/map.csv" "$best_map" "$PROTOCOL_PERIODS" "${args[@]}" <<'PYEOF'
import csv, sys
path, map_s, proto = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
cells = [a.split("=") for a in sys.argv[4:]]
rows = list(csv.DictReader(open(path)))
ours = sum(int(r["periods_run"]) for r in rows if r["periods_run"])
ms = sum(float(v) for _, v in cells) / len(cells)
print()
print(f"our map (104 cells, 1 thread), fastest of rounds : {map_s:.3f} s   ({len(rows)} cells)")
print(f"our periods (sum of periods_run in map.csv)      : {ours}")
for k, v in cells:
    f, ma = k.split("/")
    print(f"SciPy ms/period, {f} Hz m_a {ma} kg (fastest)    : {float(v):.3f}")
print(f"SciPy ms/period, mean of the two cells           : {ms:.3f}")
est_p = proto * ms / 1e3
est_o = ours * ms / 1e3
print(f"SciPy estimate, {proto} periods (issue's protocol): {est_p:.1f} s  -> ratio {est_p / map_s:.0f}x")
print(f"SciPy estimate, our {ours} periods             : {est_o:.1f} s  -> ratio {est_o / map_s:.0f}x")
print(f"RATIO_PROTOCOL {est_p / map_s:.1f}")
print(f"RATIO_SAME_PERIODS {est_o / map_s:.1f}")
PYEOF
