#!/usr/bin/env bash
# bench/cluster_scaling.sh [--grid COLSxROWS] [--stations N] [--workers LIST] [--json OUT]: issue
# 24's scaling bench on this machine. The same job — ingest of N simulated pipe-rack stations (one
# PTX file each), `normals`, `smooth` — by 1, 2 and 4 OpenMPI workers (`--cluster local:W`, each
# worker cores/W threads), then `merge`; per step the wall seconds, points/s in all and per worker,
# the bytes MPI moved (the workers' own count, printed by rank 0) and the shared filesystem's
# bytes (read: the PTX files for ingest, the points tiles and inputs for the visitors, from
# `info --json`; written: the growth of the archive directory); the engine's own overhead — the
# same visitor job rerun with nothing left to do (plan, MPI, stores opened, done tiles found),
# `mpirun -n W true` and `mpirun -n W asbuilt --version` — and the single-process run of the same
# steps. Then a projection to 10^10 points on 64 workers from these figures (the model is printed
# with it, tools/cluster/README.md). One JSON line a measurement (and all in --json OUT).
set -euo pipefail
grid=640x320 stations=8 workers_list="1 2 4" json_out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --grid) grid=$2; shift 2 ;;
    --stations) stations=$2; shift 2 ;;
    --workers) workers_list=${2//,/ }; shift 2 ;;
    --json) json_out=$2; shift 2 ;;
    *) echo "cluster_scaling: unknown option $1" >&2; exit 1 ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
asbuilt=${ASBUILT:-$here/../build/release/bin/asbuilt}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
root=(); [ "$(id -u)" = 0 ] && root=(--allow-run-as-root)
source "$here/cluster_stations.sh"  # the stations as PTX files: $files
ptx_bytes=$(cat "${files[@]}" | wc -c)
cores=$(nproc)
: >"$dir/records.jsonl"
now() { date +%s.%N; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a - b }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.0f", a / b }'; }
bytes_of() { du -sb "$1" | cut -f1; }
record() { echo "$1" | tee -a "$dir/records.jsonl"; }
# The stored bytes of layer $2 over every scan of archive $1 (federated before a merge).
layer_bytes() {
  "$asbuilt" info "$1" --json | /usr/bin/python3 -c '
import json, sys
print(sum(l["bytes"] for l in json.load(sys.stdin)["layers"] if l["name"] == sys.argv[1]))' "$2"
}
# Runs step $1 (a command line after the archive) on archive $2 with workers $3 ("" = one
# process); prints one record.
step() {
  local name=$1 archive=$2 workers=$3; shift 3
  local before after s e out mpi cluster=()
  [ -n "$workers" ] && cluster=(--cluster "local:$workers")
  before=$( [ -d "$archive" ] && bytes_of "$archive" || echo 0 )
  s=$(now)
  out=$("$asbuilt" "$@" "${cluster[@]}" --progress none 2>"$dir/err") || {
    cat "$dir/err" >&2; exit 1; }
  e=$(now)
  after=$(bytes_of "$archive")
  mpi=$(echo "$out" | sed -n 's/.*MPI moved \([0-9]*\) bytes.*/\1/p' | tail -1)
  printf '%s\n' "$out" >"$dir/last.out"
  echo "$name ${workers:-single} $(minus "$e" "$s") ${mpi:-0} $before $after"
}
points=$(( ${grid%x*} * ${grid#*x} * stations ))
echo "job: $stations scans of $grid ($points points, PTX $ptx_bytes bytes), $cores cores, load $(cut -d' ' -f1-3 /proc/loadavg)" >&2

run_job() {  # $1: workers ("" = one process); records ingest, normals, smooth, no-op, merge
  local w=$1 tag=${1:-single} a="$dir/a-${1:-single}"
  rm -rf "$a"
  local t line name secs mpi before after read_bytes threads
  threads=$(( cores / ${w:-1} )); [ "$threads" -lt 1 ] && threads=1
  for what in ingest normals smooth noop; do
    case $what in
      ingest) line=$(step ingest "$a" "$w" ingest "$a" "${files[@]}" --tile 64) ;;
      normals) line=$(step normals "$a" "$w" normals "$a") ;;
      smooth) line=$(step smooth "$a" "$w" smooth "$a") ;;
      noop) line=$(step noop "$a" "$w" normals "$a") ;;
    esac
    read -r name _ secs mpi before after <<<"$line"
    case $what in
      ingest) read_bytes=$ptx_bytes ;;
      normals|noop) read_bytes=$(layer_bytes "$a" points) ;;
      smooth) read_bytes=$(( $(layer_bytes "$a" points) + $(layer_bytes "$a" normals) )) ;;
    esac
    [ "$what" = noop ] && read_bytes=0
    record "$(printf '{"bench":"cluster_scaling","step":"%s","workers":"%s","threads":%d,"points":%d,"seconds":%s,"points_per_s":%s,"points_per_s_per_worker":%s,"mpi_bytes":%s,"fs_read_bytes":%s,"fs_written_bytes":%s}' \
      "$what" "$tag" "$threads" "$points" "$secs" \
      "$(ratio "$points" "$secs")" "$(ratio "$points" "$(awk -v s="$secs" -v w="${w:-1}" 'BEGIN { print s * w }')")" \
      "$mpi" "$read_bytes" "$(( after - before ))")"
  done
  if [ -n "$w" ]; then
    local size s e
    size=$(bytes_of "$a")
    s=$(now); "$asbuilt" merge "$a" -q; e=$(now)
    record "$(printf '{"bench":"cluster_scaling","step":"merge","workers":"%s","seconds":%s,"archive_bytes":%s}' \
      "$tag" "$(minus "$e" "$s")" "$size")"
  fi
}

run_job ""
for w in $workers_list; do
  s=$(now); mpirun --oversubscribe --bind-to none "${root[@]}" -n "$w" true; e=$(now)
  t1=$(minus "$e" "$s")
  s=$(now); mpirun --oversubscribe --bind-to none "${root[@]}" -n "$w" "$asbuilt" --version >/dev/null; e=$(now)
  t2=$(minus "$e" "$s")
  record "$(printf '{"bench":"cluster_scaling","step":"engine","workers":"%s","mpirun_true_s":%s,"mpirun_asbuilt_version_s":%s}' "$w" "$t1" "$t2")"
  run_job "$w"
done
[ -n "$json_out" ] && cp "$dir/records.jsonl" "$json_out"
/usr/bin/python3 "$here/cluster_projection.py" "$dir/records.jsonl"
