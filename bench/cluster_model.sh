#!/usr/bin/env bash
# bench/cluster_model.sh [--grid COLSxROWS] [--workers LIST] [--json OUT]: `model auto` across
# workers (issue 24) on the four-station pipe rack of SlowModelPipeRack (stations at x = 6, 20,
# 34, 48; one PTX file each), on this machine. For one process and for each W of LIST (default
# "2 4"): the stations ingested (one process, or by W workers into W shards) with normals, then
# `model auto` timed — one process, or `--cluster local:W` (each worker cores/W threads) — with
# rank 0's joining line (seconds joining, seconds of it reading points across the stores, boxes
# and points read), the bytes MPI moved (the workers' own count: the world primitives to rank 0,
# the plan, the progress rounds) and whether `model list --json` is the one process's. One JSON
# line a run (and all in --json OUT). Figures in tools/cluster/README.md.
set -euo pipefail
grid=1024x512 workers_list="2 4" json_out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --grid) grid=$2; shift 2 ;;
    --workers) workers_list=${2//,/ }; shift 2 ;;
    --json) json_out=$2; shift 2 ;;
    *) echo "cluster_model: unknown option $1" >&2; exit 1 ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
asbuilt=${ASBUILT:-$here/../build/release/bin/asbuilt}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
stations="$dir/stations.json"
cat >"$stations" <<'JSON'
{"stations": [{"position": [6, 0, 1.6]}, {"position": [20, 0, 1.6]},
              {"position": [34, 0, 1.6]}, {"position": [48, 0, 1.6]}]}
JSON
source "$here/cluster_stations.sh"  # one PTX file a station: $files
: >"$dir/records.jsonl"
now() { date +%s.%N; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a - b }'; }
cpu() { awk '{ print $14 + $15 + $16 + $17 }' /proc/$$/stat; }
# Runs the model auto of archive $1 with workers $2 ("" = one process); prints one record.
run() {
  local archive=$1 workers=$2 cluster=() s e mpi join
  [ -n "$workers" ] && cluster=(--cluster "local:$workers")
  "$asbuilt" ingest "$archive" "${files[@]}" "${cluster[@]}" -q --progress none
  "$asbuilt" normals "$archive" "${cluster[@]}" -q --progress none
  local load; load=$(cut -d' ' -f1 /proc/loadavg)
  local c0; c0=$(cpu)
  s=$(now)
  "$asbuilt" model "$archive" auto --json "${cluster[@]}" --progress none \
    >"$dir/out.json" 2>"$dir/err"
  e=$(now)
  local c1; c1=$(cpu)
  mpi=$(sed -n 's/.*MPI moved \([0-9]*\) bytes.*/\1/p' "$dir/err" | tail -1)
  join=$(grep 'joined in' "$dir/err" | tail -1 || true)
  "$asbuilt" model "$archive" list --json >"$archive.list.json"
  local same=null
  [ -n "$workers" ] && { cmp -s "$archive.list.json" "$dir/single.list.json" && same=true || same=false; }
  /usr/bin/python3 - "$workers" "$(minus "$e" "$s")" "${mpi:-0}" "$join" "$same" "$load" \
    "$dir/out.json" "$grid" "$(awk -v a="$c1" -v b="$c0" 'BEGIN { print (a - b) / 100 }')" <<'PY' |
import json, re, sys
workers, wall, mpi, join, same, load, out, grid, cpu = sys.argv[1:]
m = re.search(r"joined in ([0-9.]+) s, ([0-9.]+) s of it reading (\d+) point\(s\) in (\d+) box", join)
model = json.load(open(out))
print(json.dumps({"bench": "cluster_model", "grid": grid, "stations": 4,
                  "workers": int(workers) if workers else None, "wall_s": float(wall),
                  "children_cpu_s": float(cpu), "load": float(load),
                  "mpi_bytes": int(mpi), "features": len(model["features"]),
                  "primitives": model["primitives"],
                  "join_s": float(m.group(1)) if m else None,
                  "join_reading_s": float(m.group(2)) if m else None,
                  "points_read": int(m.group(3)) if m else None,
                  "boxes": int(m.group(4)) if m else None,
                  "model_list_as_one_process": json.loads(same)}))
PY
  tee -a "$dir/records.jsonl"
}
run "$dir/single" ""
for w in $workers_list; do run "$dir/w$w" "$w"; done
[ -n "$json_out" ] && cp "$dir/records.jsonl" "$json_out"
exit 0
