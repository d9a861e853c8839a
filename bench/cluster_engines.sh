#!/usr/bin/env bash
# bench/cluster_engines.sh [--grid COLSxROWS] [--stations N] [--workers W] [--rounds R]: the
# engine choice of issue 24 measured on loopback (tools/cluster/README.md). The same job — ingest
# of N simulated pipe-rack stations, one PTX file each, by W workers — on OpenMPI
# (`asbuilt ingest --cluster local:W`, the asbuilt binary as the MPI program: plan, counts, shards)
# and on Dask distributed (a LocalCluster of W worker processes, each task running
# `asbuilt ingest SHARD FILES`), against the single-process ingest; and each engine's own
# overhead: `mpirun -n W true` and, for Dask, its cluster's start, W no-op tasks and shutdown.
# Rounds alternate the engines; every figure is printed per round. Needs openmpi-bin and
# python3-distributed (tools/setup --bench).
set -euo pipefail
grid=1024x512 stations=8 workers=4 rounds=3
while [ $# -gt 0 ]; do
  case "$1" in
    --grid) grid=$2; shift 2 ;;
    --stations) stations=$2; shift 2 ;;
    --workers) workers=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    *) echo "cluster_engines: unknown option $1" >&2; exit 1 ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
asbuilt=${ASBUILT:-$here/../build/release/bin/asbuilt}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
root=(); [ "$(id -u)" = 0 ] && root=(--allow-run-as-root)
source "$here/cluster_stations.sh"  # the stations as PTX files: $files
points=$(( ${grid%x*} * ${grid#*x} * stations ))
now() { date +%s.%N; }
echo "job: ingest of $stations scans of $grid ($points points), $workers workers, $(nproc) cores"
for round in $(seq "$rounds"); do
  rm -rf "$dir"/out*; mkdir -p "$dir/out-dask"
  s=$(now); "$asbuilt" ingest "$dir/out-single" "${files[@]}" -q --progress none; e=$(now)
  single=$(echo "$e - $s" | bc)
  s=$(now); mpirun --oversubscribe --bind-to none "${root[@]}" -n "$workers" true; e=$(now)
  mpi_noop=$(echo "$e - $s" | bc)
  s=$(now); "$asbuilt" ingest "$dir/out-mpi" "${files[@]}" -q --progress none \
    --cluster "local:$workers"; e=$(now)
  mpi_job=$(echo "$e - $s" | bc)
  s=$(now); "$asbuilt" merge "$dir/out-mpi" -q; e=$(now)
  merge=$(echo "$e - $s" | bc)
  dask=$(/usr/bin/python3 "$here/cluster_dask_job.py" "$asbuilt" "$dir/out-dask" "$workers" \
    "${files[@]}" 2>/dev/null)
  printf 'round %d: single %.2f s | mpi no-op %.2f s, job %.2f s, merge %.2f s | %s\n' \
    "$round" "$single" "$mpi_noop" "$mpi_job" "$merge" "$dask"
done
