#!/usr/bin/python3
"""bench/cluster_projection.py RECORDS.jsonl: the table of bench/cluster_scaling.sh's records and
the projection of the same job (ingest + normals + smooth) to 10^10 points on 64 workers, from
those measured figures only (tools/cluster/README.md):

  T(P, W) = F(W) + P * sum_steps(1 / r_step) / W + M(P)

  r_step  the per-worker rate of each step measured with one worker holding the whole machine
          (`--cluster local:1`: a worker of this machine's cores, as one cluster node would be),
          its fixed part taken out: points / (step seconds - no-op job seconds);
  F(W)    the engine's fixed cost of the three steps: 3 x the no-op job (the same visitor job
          rerun with every tile done: mpirun, the ranks' start, the plan, MPI, stores opened),
          fitted as a + b*W over the measured W and extrapolated (b on this machine is mostly
          the ranks' start on 2 shared cores; across nodes ranks start in parallel, so this is
          the pessimistic end);
  M(P)    `merge`, which is serial (one LMDB writer): the measured seconds per archive byte
          times the archive's measured bytes per point times P. Optional: the federated
          archive serves the shards unmerged.
"""
import json
import sys


def main(path):
    records = [json.loads(line) for line in open(path) if line.strip()]
    steps = [r for r in records if r["step"] in ("ingest", "normals", "smooth", "noop")]
    print("| workers | step | threads/worker | wall s | M points/s | M points/s/worker | "
          "MPI bytes | FS read MB | FS written MB |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in steps:
        print(f"| {r['workers']} | {r['step']} | {r['threads']} | {r['seconds']:.2f} | "
              f"{r['points_per_s'] / 1e6:.3f} | {r['points_per_s_per_worker'] / 1e6:.3f} | "
              f"{r['mpi_bytes']} | {r['fs_read_bytes'] / 1e6:.1f} | "
              f"{r['fs_written_bytes'] / 1e6:.1f} |")
    for r in records:
        if r["step"] == "engine":
            print(f"engine alone, {r['workers']} worker(s): mpirun true {r['mpirun_true_s']:.2f} s, "
                  f"mpirun asbuilt --version {r['mpirun_asbuilt_version_s']:.2f} s")
        if r["step"] == "merge":
            print(f"merge after {r['workers']} worker(s): {r['seconds']:.2f} s for "
                  f"{r['archive_bytes'] / 1e6:.1f} MB")

    def get(step, workers):
        for r in records:
            if r["step"] == step and r["workers"] == str(workers):
                return r
        return None

    one = {s: get(s, 1) for s in ("ingest", "normals", "smooth")}
    if any(v is None for v in one.values()):
        print("projection: needs the 1-worker run")
        return
    points = one["ingest"]["points"]
    noop_one = get("noop", 1)["seconds"]
    marginal = {k: points / max(v["seconds"] - noop_one, 1e-9) for k, v in one.items()}
    seconds_per_point = sum(1.0 / r for r in marginal.values())
    noop = [(int(r["workers"]), 3 * r["seconds"]) for r in records
            if r["step"] == "noop" and r["workers"] != "single"]
    n = len(noop)
    mean_w = sum(w for w, _ in noop) / n
    mean_t = sum(t for _, t in noop) / n
    var = sum((w - mean_w) ** 2 for w, _ in noop)
    b = max(0.0, sum((w - mean_w) * (t - mean_t) for w, t in noop) / var) if var > 0 else 0.0
    a = mean_t - b * mean_w
    merges = [r for r in records if r["step"] == "merge" and r["workers"] == "1"]
    merge_s_per_byte = merges[0]["seconds"] / merges[0]["archive_bytes"]
    bytes_per_point = merges[0]["archive_bytes"] / points
    target_points, target_workers = 1e10, 64
    fixed = a + b * target_workers
    work = target_points * seconds_per_point / target_workers
    merge = merge_s_per_byte * bytes_per_point * target_points
    mpi_bytes = sum(r["mpi_bytes"] for r in steps if r["workers"] == "4")
    projection = {
        "bench": "cluster_projection", "points": target_points, "workers": target_workers,
        "per_worker_points_per_s": marginal,
        "fixed_s_a": a, "fixed_s_per_worker_b": b, "fixed_s": fixed, "work_s": work,
        "merge_s": merge, "bytes_per_point": bytes_per_point,
        "merge_bytes_per_s": 1 / merge_s_per_byte, "total_s": fixed + work + merge,
        "total_without_merge_s": fixed + work, "mpi_bytes_measured_4_workers": mpi_bytes,
    }
    print(f"projection, 10^10 points on 64 workers: fixed {fixed:.1f} s (a {a:.2f} s + "
          f"b {b:.2f} s/worker x 64) + work {work / 3600:.2f} h (per-worker "
          + ", ".join(f"{k} {r / 1e6:.3f}" for k, r in marginal.items())
          + f" M points/s) + merge {merge / 3600:.2f} h ({bytes_per_point:.2f} B/point at "
          f"{1e-6 / merge_s_per_byte:.1f} MB/s) = {(fixed + work + merge) / 3600:.2f} h; "
          f"{(fixed + work) / 3600:.2f} h left unmerged")
    print(json.dumps(projection))


if __name__ == "__main__":
    main(sys.argv[1])
