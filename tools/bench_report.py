#!/usr/bin/python3
"""tools/bench's helper: collects the benchmarks' JSON output, measures peak RSS of a command,
and writes the report (bench/results/<date>-<host>.json, .md and PNG plots).

  bench_report.py machine --into LINES             the machine and its load, before the run
  bench_report.py collect --source S --into LINES [--array F | --object F | --gbench F] < OUT
  bench_report.py rss --source S --into LINES [--tag K=V]... -- COMMAND...
  bench_report.py report --lines LINES --out BASE [...]

LINES holds one {"source": ..., "record": {...}} per line. Nothing in the report is typed in:
every figure is read from a record of this run, and a table row whose records are missing says
"not measured". Needs Debian's python3-matplotlib (tools/setup --bench).
"""
import argparse
import json
import os
import platform
import resource
import socket
import subprocess
import sys
import time


def append(into, source, record):
    with open(into, "a") as out:
        out.write(json.dumps({"source": source, "record": record}) + "\n")


def run_text(command):
    try:
        return subprocess.run(command, capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def machine():
    info = {"host": socket.gethostname(), "kernel": platform.release()}
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                info["cpu"] = line.split(":", 1)[1].strip()
                break
    info["cores"] = os.cpu_count()
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal"):
                info["memory_gib"] = round(int(line.split()[1]) / 1024 / 1024, 1)
    info["disk_df"] = run_text(["df", "-hT", "."]).splitlines()[-1:]
    info["disk_lsblk"] = run_text(["lsblk", "-d", "-o", "NAME,SIZE,TYPE,ROTA,MODEL"]).splitlines()
    info["load_average"] = list(os.getloadavg())
    return info


def versions():
    out = {}
    for package in ["libpcl-dev", "libzstd-dev", "liblmdb-dev", "libcapnp-dev", "libtbb-dev",
                    "libbenchmark-dev", "libeigen3-dev", "python3-matplotlib"]:
        version = run_text(["dpkg-query", "-W", "-f=${Version}", package])
        out[package] = version or "not installed"
    out["compiler"] = run_text(["c++", "--version"]).splitlines()[:1]
    return out


def cmd_machine(args):
    append(args.into, "machine", machine())


def cmd_collect(args):
    if args.array:
        for record in json.load(open(args.array)):
            append(args.into, args.source, record)
    elif args.object:
        append(args.into, args.source, json.load(open(args.object)))
    elif args.gbench:
        data = json.load(open(args.gbench))
        for bench in data.get("benchmarks", []):
            append(args.into, args.source, bench)
    else:
        for line in sys.stdin:
            line = line.strip()
            if line.startswith("{"):
                try:
                    append(args.into, args.source, json.loads(line))
                except json.JSONDecodeError:
                    pass


def cmd_rss(args):
    command = args.command[1:] if args.command and args.command[0] == "--" else args.command
    start = time.monotonic()
    code = subprocess.run(command, check=False).returncode
    wall = time.monotonic() - start
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    record = {"command": " ".join(command), "exit_code": code, "wall_s": wall,
              "peak_rss_mib": peak_kib / 1024}
    for tag in args.tag:
        key, value = tag.split("=", 1)
        record[key] = int(value) if value.isdigit() else value
    append(args.into, args.source, record)
    if code != 0:
        sys.exit(f"bench_report: {record['command']} exited {code}")


# ---------------------------------------------------------------------------------------------
# The report.

def fmt(value, digits=3):
    if value is None:
        return "not measured"
    if isinstance(value, str):
        return value
    if value == 0:
        return "0"
    magnitude = abs(value)
    if magnitude >= 1e6:
        return f"{value / 1e6:.{max(digits - 1, 1)}f} M"
    if magnitude >= 100:
        return f"{value:.0f}"
    if magnitude >= 1:
        return f"{value:.{max(digits - 2, 1)}f}"
    return f"{value:.{digits}f}"


def ratio(a, b):
    if a is None or b is None or b == 0:
        return None
    return a / b


class Table:
    def __init__(self, title, note=""):
        self.title, self.note, self.rows = title, note, []

    def add(self, what, unit, engine, baseline_name, baseline, r=None):
        if r is None:
            r = ratio(engine, baseline)
        self.rows.append((what, unit, engine, baseline_name, baseline, r))

    def markdown(self):
        out = [f"### {self.title}", ""]
        if self.note:
            out += [self.note, ""]
        out += ["| measure | unit | asbuilt | baseline | baseline figure | ratio |",
                "|---|---|---|---|---|---|"]
        for what, unit, engine, baseline_name, baseline, r in self.rows:
            out.append(f"| {what} | {unit} | {fmt(engine)} | {baseline_name or '—'} | "
                       f"{fmt(baseline) if baseline_name else '—'} | "
                       f"{fmt(r) if baseline_name or r is not None else '—'} |")
        return "\n".join(out) + "\n"


def get(record, *path):
    for key in path:
        if not isinstance(record, dict) or key not in record:
            return None
        record = record[key]
    return record


def by_source(records, source):
    return [r for s, r in records if s == source]


def find(records, source, **match):
    for r in by_source(records, source):
        if all(r.get(k) == v for k, v in match.items()):
            return r
    return None


def mesh_runs(records):
    """One dict per asbuilt_bench_mesh run: its mesh_pass, pcl_organized_fast_mesh, bytes and
    export records (each run prints its mesh_pass first), sorted by tile size."""
    runs = []
    for r in by_source(records, "mesh"):
        if r.get("bench") == "mesh_pass":
            runs.append({"mesh_pass": r})
        elif runs and r.get("bench"):
            runs[-1][r["bench"]] = r
    return sorted(runs, key=lambda run: run["mesh_pass"].get("tile", 0))


def storage_tables(records):
    rows = sorted(by_source(records, "storage"), key=lambda r: r.get("tile_size", 0))
    if not rows:
        return []
    t = Table(f"Tile store (asbuilt_bench_storage, a {fmt(rows[0].get('points'))}-point "
              "simulated pipe-rack scan at each tile size)",
              "Sequential read = LMDB cursor + checksum + Zstd + Cap'n Proto + columns; "
              "baseline = Zstd-decoding the same frames from memory.")
    for r in rows:
        tile = r["tile_size"]
        t.add(f"tile {tile}: sequential read + decode", "MB/s (raw)", r.get("sequential_read_mb_s"),
              "Zstd decode", r.get("zstd_decode_mb_s"), r.get("sequential_vs_zstd_ratio"))
        t.add(f"tile {tile}: bytes per point", "B", r.get("bytes_per_point"), "", None)
        t.add(f"tile {tile}: random read p50 (LMDB get + decode)", "µs",
              r.get("cold_read_p50_us"), "cache hit p50", r.get("warm_read_p50_us"))
        t.add(f"tile {tile}: random read p99", "µs", r.get("cold_read_p99_us"), "", None)
        t.add(f"tile {tile}: write (encode + commit)", "MB/s (raw)", r.get("write_mb_s"), "", None)
    return [t]


def visitor_tables(records):
    raw = find(records, "visitors", bench="raw_read_decode")
    if raw is None:
        return []
    t = Table(f"Visitors (asbuilt_bench_visitors, a {fmt(raw.get('points'))}-point scan, tile 64)",
              f"Baseline = every tile read and decoded in parallel ({raw.get('threads')} threads), "
              "the floor a pass cannot beat.")
    base = raw.get("points_per_s")
    for name in ["noop_pass", "smooth_tukey", "smooth_lorentz", "smooth_ls", "normals"]:
        r = find(records, "visitors", bench=name)
        t.add(name, "points/s", get(r, "points_per_s"), "raw read + decode", base)
    tl = find(records, "visitors", bench="tukey_vs_lorentz")
    if tl:
        t.add("Tukey over Lorentzian speed", "×", tl.get("speedup"), "seed 000 §4.1 reports",
              tl.get("paper"))
    tables = [t]
    engine_raw = find(records, "engine", bench="raw_read_decode")
    engine_pass = find(records, "engine", bench="noop_pass")
    if engine_raw and engine_pass:
        e = Table(f"Visitor engine overhead (asbuilt_bench_visitors --engine-only, a "
                  f"{fmt(engine_raw.get('points'))}-point scan, tile 64)",
                  f"A no-op visitor through the whole scheduler against every tile read and "
                  f"decoded in parallel; best of {engine_raw.get('best_of')} alternating runs "
                  "each. Target: ratio ≥ 0.8.")
        e.add("noop_pass", "points/s", engine_pass.get("points_per_s"), "raw read + decode",
              engine_raw.get("points_per_s"))
        tables.append(e)
    return tables


def smoothing_tables(records):
    tukey = find(records, "smoothing", bench="smooth_tukey")
    if tukey is None:
        return []
    mls = find(records, "smoothing", bench="pcl_mls")
    pcl_ok = mls is not None and "skipped" not in mls
    t = Table(f"Smoothing against PCL (asbuilt_bench_smoothing, the analytic scene with truth, "
              f"{fmt(tukey.get('points'))} points, 1 % outliers, mixed pixels)",
              "asbuilt: a visitor job at tile 64, window 7 × 7; PCL 1.13 MovingLeastSquares "
              "(order 2, in memory, kd-tree included) with the radius whose median "
              f"neighbourhood holds {mls.get('median_neighbours') if pcl_ok else '—'} points "
              f"({mls.get('radius_m') if pcl_ok else '—'} m). RMS: distance to the true "
              "surfaces over the truth-clean points each method keeps. Target: Tukey ≥ 5× PCL "
              "MLS points/s at equal or lower RMS, keeping ≥ 95 % of the points.")
    for name in ["smooth_tukey", "smooth_lorentz", "smooth_ls"]:
        r = find(records, "smoothing", bench=name)
        t.add(f"{name} points/s", "points/s", get(r, "points_per_s"), "PCL MLS",
              get(mls, "points_per_s") if pcl_ok else None)
        t.add(f"{name} RMS", "mm", get(r, "rms_clean_mm"), "PCL MLS",
              get(mls, "rms_clean_mm") if pcl_ok else None)
        t.add(f"{name} points kept", "fraction", get(r, "kept"), "PCL MLS",
              get(mls, "kept") if pcl_ok else None)
    raw = find(records, "smoothing", bench="raw")
    if raw:
        t.add("raw points RMS", "mm", raw.get("rms_clean_mm"), "", None)
    tl = find(records, "smoothing", bench="tukey_vs_lorentz")
    if tl:
        t.add("Tukey over Lorentzian speed", "×", tl.get("speedup"), "seed 000 §4.1 reports",
              tl.get("paper"))
    n = Table("Normals against PCL (asbuilt_bench_smoothing, same scene)",
              "asbuilt: the normals visitor, window 5 × 5; PCL NormalEstimationOMP with k = 25 "
              "nearest neighbours, in memory. Angle errors on truth-clean points.")
    ours = find(records, "smoothing", bench="normals")
    pcl_n = find(records, "smoothing", bench="pcl_normals")
    n.add("points/s", "points/s", get(ours, "points_per_s"), "PCL NormalEstimationOMP",
          get(pcl_n, "points_per_s"))
    for surface in ["floor", "wall", "pipe"]:
        for stat in ["mean", "p95"]:
            key = f"{surface}_{stat}_deg"
            n.add(f"{surface} angle error, {stat}", "°", get(ours, key), "PCL", get(pcl_n, key))
    return [t, n]


def image_tables(records):
    header = find(records, "image", bench="image")
    decode = find(records, "image", phase="decode tiles")
    image = find(records, "image", phase="reflectance image")
    if image is None:
        return []
    t = Table(f"Image (asbuilt_bench_image, pipe-rack {get(header, 'grid')}, tile "
              f"{get(header, 'tile')})", "Baseline = reading and decoding the same tiles alone.")
    t.add(f"reflectance image {get(image, 'size')}", "s", image.get("seconds"),
          "decode tiles", get(decode, "seconds"))
    t.add("peak RSS", "MiB", image.get("peak_rss_mib"), "decode tiles",
          get(decode, "peak_rss_mib"))
    return [t]


def mesh_tables(records):
    runs = mesh_runs(records)
    if not runs:
        return []
    t = Table(f"Grid mesh (asbuilt_bench_mesh, grid {runs[0]['mesh_pass'].get('grid')})",
              "Baseline = PCL OrganizedFastMesh (one thread, in memory) on the same organized "
              "cloud; export against fwrite of as many bytes.")
    for run in runs:
        r, pcl = run["mesh_pass"], run.get("pcl_organized_fast_mesh")
        t.add(f"tile {r.get('tile')}: mesh pass ({r.get('threads')} threads)", "triangles/s",
              r.get("triangles_per_s"), f"PCL {pcl.get('pcl', '')}" if pcl else
              "PCL (not built)", get(pcl, "triangles_per_s"))
        e = run.get("export")
        t.add(f"tile {r.get('tile')}: PLY export", "MB/s", get(e, "mb_per_s"), "fwrite",
              get(e, "raw_write_mb_per_s"))
        b = run.get("bytes")
        t.add(f"tile {r.get('tile')}: points + mesh bytes per vertex", "B",
              get(b, "points_and_mesh_bytes_per_vertex"), "target", get(b, "target"))
    return [t]


def detect_tables(records):
    seed = find(records, "detect", bench="seed_cylinder")
    ours = find(records, "detect", bench="detect")
    ransac = find(records, "detect", bench="cgal_efficient_ransac")
    growing = find(records, "detect", bench="cgal_region_growing")
    tables = []
    if seed:
        t = Table(f"Seed to fitted cylinder (asbuilt_bench_detect, {seed.get('points')} points "
                  f"on the pipe, one thread)",
                  "Lattice growth with the stored normals (`algorithms/lattice_growth.hpp`) "
                  "against the MeshView growth with one-ring normals (`asbuilt fit`) on the same "
                  "2° seed; the latter stops after a few thousand vertices, so its rate is "
                  "per vertex. Target: under 200 ms warm.")
        t.add("seed → fitted cylinder, warm (decoded tiles kept)", "ms",
              seed.get("lattice_warm_ms"), "target", 200)
        t.add("seed → fitted cylinder, cold (fresh view, page cache warm)", "ms",
              seed.get("lattice_cold_ms"), "target", 200)
        t.add("growth rate, cold", "points/s", seed.get("points_per_s_cold"),
              f"MeshView ({seed.get('mesh_vertices')} vertices)",
              seed.get("mesh_vertices_per_s"))
        t.add("tiles decoded", "tiles", seed.get("tiles_loaded"), None, None)
        t.add("fitted radius (truth 0.6 m)", "m", seed.get("radius"), "MeshView",
              seed.get("mesh_radius"))
        tables.append(t)
    if ours:
        t = Table(f"Whole-scan detection (asbuilt_bench_detect, simulated hall, "
                  f"{ours.get('points')} points, one thread)",
                  "Same points and normals for all; truth primitives of at least 800 visible "
                  "points; a detection is false when no truth primitive of its type holds most "
                  "of its points.")
        for name, r in [(f"CGAL {get(ransac, 'cgal') or ''} efficient RANSAC", ransac),
                        (f"CGAL {get(growing, 'cgal') or ''} region growing", growing)]:
            t.add("detection", "points/s", ours.get("points_per_s"), name,
                  get(r, "points_per_s"))
            t.add(f"found (of {ours.get('truth')})", "primitives", ours.get("found"), name,
                  get(r, "found"))
            t.add("false", "primitives", ours.get("false"), name, get(r, "false"))
            t.add("detected", "primitives", ours.get("detected"), name, get(r, "detected"))
        tables.append(t)
    return tables


def model_tables(records):
    r = find(records, "model")
    if not r:
        return []
    t = Table(f"Automatic modelling (asbuilt_bench_model, simulated pipe rack, "
              f"{r.get('points')} points, {r.get('scans')} scan(s))",
              "Detection feeds the modelling; both in the same run. Scored against the "
              f"simulator's truth parts visible with at least {r.get('min_points')} points; "
              "the acceptance targets are the issue's (pipes 95 %, elbows 90 %, tees, "
              "reducers and flanges 85 %, false parts 5 %).")
    ms = lambda key: None if r.get(key) is None else 1000 * r.get(key)
    detect = ms("detect_seconds")
    t.add("detection (detect, 2 threads)", "ms", detect, None, None)
    t.add("automatic modelling from the primitives", "ms", ms("model_seconds"), "detection",
          detect)
    t.add("STEP export", "ms", ms("step_export_seconds"), "detection", detect)
    t.add("STEP read back and checked", "ms", ms("step_read_check_seconds"), "detection",
          detect)
    total = sum(r.get(k) or 0 for k in ("detect_seconds", "model_seconds", "step_export_seconds"))
    t.add("detection + modelling + STEP, end to end", "s", total, "target", 60)
    t.add("STEP volume vs exported, relative", "", r.get("step_volume_relative_error"), None,
          None)
    score = r.get("score") or {}
    targets = {"pipe": 0.95, "elbow": 0.90, "tee": 0.85, "reducer": 0.85, "flange": 0.85}
    for role, x in sorted((score.get("roles") or {}).items()):
        truth = x.get("truth") or 0
        found = x.get("found")
        share = found / truth if truth else None
        t.add(f"{role}s found (of {truth} visible)", "share", share, "target",
              targets.get(role))
        t.add(f"{role}s: standard size right (of found)", "parts", x.get("size_right"), None,
              None)
        t.add(f"{role}s: worst centre-line error", "mm", x.get("max_centre_line_error_mm"),
              "target", 5)
        t.add(f"{role}s: volume within 1 %", "parts", x.get("volume_within_1_percent"), None,
              None)
    features = score.get("features") or 0
    t.add(f"false parts (of {features})", "share",
          (score.get("false") or 0) / features if features else None, "target", 0.05)
    return [t]


def registration_tables(records):
    pair = find(records, "registration", bench="pair")
    ours = find(records, "registration", bench="asbuilt_icp")
    if not ours:
        return []
    points = get(pair, "source_points")
    t = Table(f"Scan-to-scan ICP (asbuilt_bench_registration, two {ours.get('scene')} stations of "
              f"{ours.get('grid')}{f', {points} points each' if points else ''}, "
              f"--memory {(ours.get('memory_bytes') or 0) >> 20} MiB)",
              "asbuilt: point-to-plane ICP from the archive (sampling included); PCL: the same "
              "samples from the same perturbed start (sampling not included). Errors against "
              "the simulator's truth poses.")
    for name, key in [("PCL ICP", "pcl_icp"), ("PCL GICP", "pcl_gicp")]:
        r = find(records, "registration", bench=key)
        t.add("wall time", "s", ours.get("seconds"), name, get(r, "align_seconds"))
        t.add("CPU time", "s", ours.get("cpu_seconds"), name, get(r, "cpu_seconds"))
        t.add("rotation error", "°", ours.get("rotation_error_deg"), name,
              get(r, "rotation_error_deg"))
        t.add("translation error", "m", ours.get("translation_error_m"), name,
              get(r, "translation_error_m"))
        t.add("peak RSS", "KiB", ours.get("peak_rss_kib"), name, get(r, "peak_rss_kib"))
    return [t]


def distance_tables(records):
    sizes = find(records, "distance", method=None)
    ours = [r for r in by_source(records, "distance") if r.get("method") == "asbuilt"]
    if not ours:
        return []
    one = next((r for r in ours if r.get("threads") == 1), ours[0])
    best = max(ours, key=lambda r: r.get("threads") or 0)
    cc = find(records, "distance", method="cloudcompare_c2m")
    t = Table(f"Distance field K (asbuilt_bench_distance, {get(sizes, 'sector_triangles')} sector "
              f"triangles against {get(sizes, 'model_triangles')} model triangles)",
              "asbuilt: CGAL AABB tree, exact, pseudo-normal signs; CloudCompare 2.11 "
              "-C2M_DIST on the same pair (its own distance time; the process includes load "
              "and save).")
    t.add("distances, 1 thread", "s", one.get("query_seconds"), "CloudCompare",
          get(cc, "distance_seconds"))
    t.add(f"distances, {best.get('threads')} threads", "s", best.get("query_seconds"),
          "CloudCompare", get(cc, "distance_seconds"))
    def scaled(value, factor):
        return value * factor if isinstance(value, (int, float)) else None
    t.add("max error against the known offsets", "mm",
          scaled(one.get("max_error_vs_truth_m"), 1e3), "", None)
    t.add("max difference from CloudCompare", "µm", scaled(get(cc, "max_abs_diff_m"), 1e6), "",
          None)
    t.add("signs equal", "share", get(cc, "same_sign_fraction"), "", None)
    return [t]


def table51_tables(records):
    r = find(records, "table51", bench="table51")
    if r is None:
        return []
    t = Table(f"Solid update, seed 001 Table 5.1 (asbuilt_bench_table51, a sector of "
              f"{r.get('sector_triangles')} triangles; the seed's {r.get('seed_triangles'):.0f})",
              "Seed: its prototype on an 8-core i7 (Table 5.1); asbuilt: best of the rounds, each "
              "a fresh child process on a fresh archive copy. Targets: < 10 s each.")
    t.add("stages 1-7", "s", r.get("stages_1_7_seconds"), "seed 001",
          r.get("seed_stages_1_7_seconds"))
    t.add("stage 8 (Boolean)", "s", r.get("stage_8_seconds"), "seed 001",
          r.get("seed_stage_8_seconds"))
    t.add("stage 8 with H written as STEP", "s", r.get("stage_8_with_step_seconds"), "", None)
    t.add("peak RSS, stages 1-8", "MiB", r.get("peak_rss_mib_stages_1_8"), "--memory",
          r.get("memory_mib"))
    return [t]


def cluster_tables(records):
    rows = [r for r in by_source(records, "cluster") if r.get("bench") == "cluster_scaling"]
    projection = find(records, "cluster", bench="cluster_projection")
    if not rows:
        return []
    t = Table("Jobs across workers (bench/cluster_scaling.sh: ingest, normals, smooth of "
              f"{rows[0].get('points')} points on OpenMPI workers of this machine)",
              "Baseline: the same step in one process, same run. On 2 cores more workers cannot "
              "beat one process; the ratio is the engine's cost (tools/cluster/README.md).")
    single = {r["step"]: r for r in rows if r.get("workers") == "single"}
    for r in rows:
        if r.get("workers") == "single" or r["step"] not in single:
            continue
        t.add(f"{r['step']} on {r['workers']} worker(s) (MPI {r.get('mpi_bytes')} B)", "s",
              r.get("seconds"), "one process", single[r["step"]].get("seconds"))
    if projection:
        t.add("projection: 10^10 points on 64 workers, unmerged", "h",
              projection["total_without_merge_s"] / 3600, "", None)
        t.add("projection: the same merged", "h", projection["total_s"] / 3600, "", None)
    return [t]


def api_tables(records):
    r = find(records, "api")
    if r is None:
        return []
    t = Table(f"Query API (asbuilt_bench_api, {r.get('point_tiles')} point tiles)",
              "Server = a child process on loopback; baseline = the same work in-process.")
    for kind in ["raw", "decoded"]:
        for clients in [1, 4]:
            key = f"{kind}_{clients}_clients"
            t.add(f"{kind} tiles to {clients} client(s)", "MB/s", get(r, key, "server", "mb_per_s"),
                  "in-process", get(r, key, "in_process", "mb_per_s"))
    t.add("points in 2 m boxes p50", "ms", get(r, "points", "server", "p50_ms"), "in-process",
          get(r, "points", "in_process", "p50_ms"))
    t.add("points in 2 m boxes p99", "ms", get(r, "points", "server", "p99_ms"), "in-process",
          get(r, "points", "in_process", "p99_ms"))
    under = r.get("under_ingest") or r.get("ingest")
    if isinstance(under, dict):
        for key, value in sorted(under.items()):
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                t.add(f"under ingest: {key}", "", value, "", None)
    return [t]


def formats_tables(records):
    rows = by_source(records, "ingest_formats")
    if not rows:
        return []
    t = Table("E57 and LAS ingest (asbuilt_bench_ingest_formats, defaults)",
              "Baseline = reading the same file to /dev/null.")
    for fmt_name in ["e57", "las"]:
        read = find(records, "ingest_formats", format=fmt_name, phase="read")
        for phase in ["decode", "ingest"]:
            r = find(records, "ingest_formats", format=fmt_name, phase=phase)
            t.add(f"{fmt_name} {phase}", "M points/s", get(r, "mpoints_per_s"), "read",
                  get(read, "mpoints_per_s"))
            t.add(f"{fmt_name} {phase} peak RSS", "MiB", get(r, "peak_rss_mib"), "", None)
    return [t]


def points_tables(records):
    ratios = find(records, "ingest_points", bench="ingest_ratios")
    if ratios is None:
        return []
    t = Table(f"PTX text and binary PLY ingest (asbuilt_bench_ingest, {fmt(ratios.get('points'))} "
              f"points of the simulated p8m scan, {ratios.get('threads')} threads, --memory "
              f"{fmt(ratios.get('memory_mib'))} MiB, load average {ratios.get('load_average')} at "
              "the start)",
              "Baselines = the same file to /dev/null, and PCL "
              f"{ratios.get('pcl')} loadPLYFile / loadPCDFile (into a PCLPointCloud2) of the same "
              "points as binary PLY and binary PCD. Ratios are in points/s (asbuilt / baseline); "
              "CPU = user + system seconds of the phase's process.")
    read = {f: find(records, "ingest_points", format=f, phase="read") for f in ["ptx", "ply"]}
    pcl_ply = find(records, "ingest_points", phase="pcl ply load")
    pcl_pcd = find(records, "ingest_points", phase="pcl pcd load")
    for f in ["ptx", "ply"]:
        r = find(records, "ingest_points", format=f, phase="ingest")
        rate = get(r, "mpoints_per_s")
        t.add(f"{f} ingest", "M points/s", rate, f"{f} to /dev/null",
              get(read[f], "mpoints_per_s"))
        t.add(f"{f} ingest", "M points/s", rate, "PCL loadPLYFile", get(pcl_ply, "mpoints_per_s"))
        t.add(f"{f} ingest", "M points/s", rate, "PCL loadPCDFile", get(pcl_pcd, "mpoints_per_s"))
        t.add(f"{f} ingest CPU", "s", get(r, "cpu_seconds"), "wall", get(r, "seconds"))
        t.add(f"{f} ingest peak RSS", "MiB", get(r, "peak_rss_mib"), "PCL loadPLYFile",
              get(pcl_ply, "peak_rss_mib"))
    return [t]


def simulator_tables(records):
    rows = by_source(records, "simulator")
    if not rows:
        return []
    t = Table("Scanner simulator (asbuilt_bench_simulator, defaults)",
              "Baseline = brute force (every object per ray).")
    for r in rows:
        if r.get("bench") == "simulator_rays":
            t.add(f"{r['scene']}: rays", "rays/s", r.get("rays_per_s"), "brute force",
                  r.get("brute_force_rays_per_s"))
        elif r.get("bench") == "simulator_points":
            t.add(f"{r['scene']}: whole pipeline to /dev/null", "points/s", r.get("points_per_s"),
                  "", None)
        elif r.get("bench") == "simulator_stream":
            t.add(f"stream {fmt(r.get('points'))} points of {r.get('scene')}", "s",
                  r.get("seconds"), "", None)
            t.add("  peak RSS", "MiB", r.get("peak_rss_mib"), "", None)
    return [t]


def robust_tables(records):
    rows = by_source(records, "robust_weights")
    if not rows:
        return []
    t = Table("Robust weights (asbuilt_bench_robust_weights, Google Benchmark)",
              "Baseline = the least-squares weight (the cheapest), same run.")
    ls = [r for r in rows if "least_squares" in r.get("name", "")]
    base = ls[0].get("cpu_time") if ls else None
    for r in rows:
        t.add(r.get("name"), r.get("time_unit", "ns") + " CPU", r.get("cpu_time"),
              ls[0]["name"] if ls else "", base)
    return [t]


def io_tables(records):
    r = find(records, "io", bench="io")
    if r is None:
        return []
    values = {}
    for row in r.get("rows", []):
        values[(row["measure"], row["threads"])] = row["value"]
    note = (f"`asbuilt bench io --cold` on {r.get('file_system')}, "
            f"{fmt(r.get('size_bytes') / 2**20)} MiB of scratch data: {r.get('tiles')} tiles of "
            f"{r.get('tile_size')}² ({fmt(r.get('points'))} points). Cold cache: archive by "
            f"{r.get('archive_cold_method')}, {100 * r.get('resident_after_drop', -1):.1f} % of its "
            f"pages resident after the drop, cold_effective = {r.get('cold_effective')}; plain "
            f"files by {r.get('plain_cold_method')}.")
    t = Table("Machine I/O (asbuilt bench io)", note)
    pairs = [
        ("tile_sequential_read_warm", "MB/s (stored)", "plain_sequential_read_warm", "plain read, warm"),
        ("tile_sequential_read_cold", "MB/s (stored)", "plain_sequential_read_cold", "plain read, cold"),
        ("tile_decode", "MB/s (raw)", "zstd_decode", "Zstd decode"),
        ("tile_random_read_warm", "tiles/s", None, ""),
        ("tile_random_read_warm_p99", "µs", None, ""),
        ("tile_random_read_cold", "tiles/s", None, ""),
        ("tile_random_read_cold_p99", "µs", None, ""),
        ("plain_sequential_write_fsync", "MB/s", None, ""),
        ("lmdb_commit_p50", "ms", None, ""),
        ("lmdb_commit_p99", "ms", None, ""),
    ]
    for threads in r.get("threads", []):
        for measure, unit, base, base_name in pairs:
            t.add(f"{measure} ({threads} thr)", unit, values.get((measure, threads)), base_name,
                  values.get((base, threads)) if base else None)
    return [t]


def ingest_tables(records):
    rss = sorted(by_source(records, "ingest_rss"), key=lambda r: r["points"])
    thr = sorted(by_source(records, "ingest_threads"), key=lambda r: r["threads"])
    tables = []
    if rss:
        t = Table("Ingest peak RSS against archive size (PTX, tile 64, --memory 1G)",
                  "Each ingest a fresh process; peak RSS from getrusage of the child.")
        for r in rss:
            t.add(f"{fmt(r['points'])} points", "MiB", r["peak_rss_mib"], "", None)
            t.add(f"{fmt(r['points'])} points: rate", "points/s", r["points"] / r["wall_s"], "",
                  None)
        tables.append(t)
    if thr:
        t = Table(f"Ingest rate against threads (PTX, {fmt(thr[0]['points'])} points, tile 64)",
                  "Baseline = the same ingest on one thread.")
        one = next((r for r in thr if r["threads"] == 1), None)
        base = one["points"] / one["wall_s"] if one else None
        for r in thr:
            t.add(f"{r['threads']} thread(s)", "points/s", r["points"] / r["wall_s"],
                  "1 thread", base)
        tables.append(t)
    return tables


def plots(records, base):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    made = []
    name = os.path.basename(base)
    storage = sorted(by_source(records, "storage"), key=lambda r: r["tile_size"])
    runs = mesh_runs(records)
    if storage or runs:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        if storage:
            tiles = [r["tile_size"] for r in storage]
            axes[0].plot(tiles, [r["sequential_read_mb_s"] for r in storage], "o-",
                         label="asbuilt sequential read + decode")
            axes[0].plot(tiles, [r["zstd_decode_mb_s"] for r in storage], "s--",
                         label="baseline: Zstd decode")
            axes[0].set_xscale("log", base=2)
            axes[0].set_xticks(tiles, [str(t) for t in tiles])
            axes[0].set_xlabel("tile size (cells)")
            axes[0].set_ylabel("MB/s (decoded bytes)")
            axes[0].set_title("Tile store read")
            axes[0].set_ylim(bottom=0)
            axes[0].legend(fontsize=8)
        if runs:
            tiles = [run["mesh_pass"]["tile"] for run in runs]
            axes[1].plot(tiles, [run["mesh_pass"]["triangles_per_s"] / 1e6 for run in runs], "o-",
                         label=f"asbuilt mesh pass ({runs[0]['mesh_pass'].get('threads')} thr)")
            with_pcl = [run for run in runs if "pcl_organized_fast_mesh" in run]
            if with_pcl:
                axes[1].plot([run["mesh_pass"]["tile"] for run in with_pcl],
                             [run["pcl_organized_fast_mesh"]["triangles_per_s"] / 1e6
                              for run in with_pcl], "s--",
                             label="baseline: PCL OrganizedFastMesh (1 thr)")
            axes[1].set_ylim(bottom=0)
            axes[1].set_xscale("log", base=2)
            axes[1].set_xticks(tiles, [str(t) for t in tiles])
            axes[1].set_xlabel("tile size (cells)")
            axes[1].set_ylabel("M triangles/s")
            axes[1].set_title("Grid mesh")
            axes[1].legend(fontsize=8)
        fig.tight_layout()
        path = f"{base}-tile-size.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        made.append(("Throughput against tile size", os.path.basename(path)))
    rss = sorted(by_source(records, "ingest_rss"), key=lambda r: r["points"])
    if rss:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.plot([r["points"] / 1e6 for r in rss], [r["peak_rss_mib"] for r in rss], "o-",
                label="asbuilt ingest peak RSS")
        ax.axhline(1024, color="grey", linestyle=":", label="--memory 1G budget")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("points in the scan (M)")
        ax.set_ylabel("peak RSS (MiB)")
        ax.set_ylim(bottom=0)
        ax.set_title("Peak RSS against archive size")
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = f"{base}-rss.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        made.append(("Peak RSS against archive size", os.path.basename(path)))
    thr = sorted(by_source(records, "ingest_threads"), key=lambda r: r["threads"])
    if thr:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.bar([str(r["threads"]) for r in thr], [r["points"] / r["wall_s"] / 1e6 for r in thr])
        ax.set_xlabel("ingest threads")
        ax.set_ylabel("M points/s")
        ax.set_title(f"Ingest rate against threads (PTX, {thr[0]['points'] / 1e6:.1f} M points)")
        fig.tight_layout()
        path = f"{base}-threads.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        made.append(("Ingest rate against threads", os.path.basename(path)))
    return made


def cmd_report(args):
    records = []
    with open(args.lines) as f:
        for line in f:
            entry = json.loads(line)
            records.append((entry["source"], entry["record"]))
    start_machine = next((r for s, r in records if s == "machine"), None) or machine()
    end_machine = machine()
    git = run_text(["git", "rev-parse", "--short", "HEAD"])
    dirty = run_text(["git", "status", "--porcelain", "--untracked-files=no"])
    vers = versions()
    pcl_seen = next((r.get("pcl") for s, r in records if s == "mesh" and r.get("pcl")), None)
    meta = {
        "format": "asbuilt-bench-results", "version": 1,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "git": git + (" (with uncommitted changes)" if dirty else ""),
        "build_dir": args.build_dir, "only": args.only, "full": bool(int(args.full)),
        "seconds": int(args.seconds), "machine": start_machine,
        "load_average_end": end_machine["load_average"], "versions": vers,
        "pcl_reported_by_mesh_bench": pcl_seen,
        "records": [{"source": s, "record": r} for s, r in records if s != "machine"],
    }
    with open(args.out + ".json", "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")

    tables = []
    for make in [io_tables, storage_tables, visitor_tables, smoothing_tables, image_tables,
                 mesh_tables, detect_tables, model_tables, registration_tables, distance_tables, table51_tables,
                 cluster_tables, api_tables,
                 formats_tables, points_tables, simulator_tables, robust_tables, ingest_tables]:
        tables += make(records)
    figures = plots(records, args.out)

    m = start_machine
    md = [f"# Benchmark report {meta['date']} on {m['host']}", "",
          f"Made by `tools/bench` ({'--full' if meta['full'] else 'default mode'}"
          f"{', --only ' + args.only if args.only != 'all' else ''}) in {meta['seconds']} s, "
          f"commit {meta['git']}, build `{args.build_dir}` (Release). Every figure below comes "
          f"from a measurement of this run; the raw records are in "
          f"`{os.path.basename(args.out)}.json`. Ratios are asbuilt / baseline (for times and "
          f"latencies, above 1 means asbuilt is slower).", "",
          "## Machine", "",
          f"- CPU: {m.get('cpu')}, {m.get('cores')} cores; memory {m.get('memory_gib')} GiB; "
          f"kernel {m.get('kernel')}",
          f"- disk (df -hT of the checkout): `{' '.join(m.get('disk_df', []))}`",
          f"- block devices (lsblk): " + "; ".join(f"`{l}`" for l in m.get("disk_lsblk", [])),
          f"- load average (1, 5, 15 min) at the start: "
          f"{', '.join(f'{x:.2f}' for x in m.get('load_average', []))}; at the end: "
          f"{', '.join(f'{x:.2f}' for x in end_machine['load_average'])}", "",
          "## Baseline versions", "",
          "| package | version |", "|---|---|"]
    for package, version in vers.items():
        if package == "compiler":
            continue
        md.append(f"| {package} | {version} |")
    md.append(f"| compiler | {' '.join(vers.get('compiler', []))} |")
    if pcl_seen:
        md.append(f"| PCL reported by asbuilt_bench_mesh | {pcl_seen} |")
    md += ["", "## Plots", ""]
    for title, path in figures:
        md += [f"### {title}", "", f"![{title}]({path})", ""]
    md += ["## Tables", ""]
    for t in tables:
        md.append(t.markdown())
    if args.notes:
        md += ["## Notes", "", open(args.notes).read().strip(), ""]
    with open(args.out + ".md", "w") as f:
        f.write("\n".join(md))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command_name", required=True)
    p = sub.add_parser("machine")
    p.add_argument("--into", required=True)
    p.set_defaults(run=cmd_machine)
    p = sub.add_parser("collect")
    p.add_argument("--source", required=True)
    p.add_argument("--into", required=True)
    p.add_argument("--array")
    p.add_argument("--object")
    p.add_argument("--gbench")
    p.set_defaults(run=cmd_collect)
    p = sub.add_parser("rss")
    p.add_argument("--source", required=True)
    p.add_argument("--into", required=True)
    p.add_argument("--tag", action="append", default=[])
    p.add_argument("command", nargs=argparse.REMAINDER)
    p.set_defaults(run=cmd_rss)
    p = sub.add_parser("report")
    p.add_argument("--lines", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--build-dir", default="build/release")
    p.add_argument("--only", default="all")
    p.add_argument("--full", default="0")
    p.add_argument("--seconds", default="0")
    p.add_argument("--notes", help="a Markdown file appended as the report's Notes")
    p.set_defaults(run=cmd_report)
    args = parser.parse_args()
    args.run(args)


if __name__ == "__main__":
    main()
