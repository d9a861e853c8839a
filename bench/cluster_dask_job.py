# bench/cluster_engines.sh's Dask side: a LocalCluster of N worker processes placing the same
# ingest partitions as `asbuilt ingest --cluster local:N` (files round-robin, one shard each),
# each task running the asbuilt binary (no job logic in Python). Prints one line of seconds:
# import, cluster start, N no-op tasks, the job, shutdown. Usage:
#   /usr/bin/python3 cluster_dask_job.py ASBUILT OUT_DIR N FILE...
import subprocess
import sys
import time

def noop(i):
    return i

def ingest(asbuilt, out, n, files, r):
    mine = [f for i, f in enumerate(files) if i % n == r]
    p = subprocess.run([asbuilt, "ingest", f"{out}/shard{r}", *mine, "--threads", "1", "--progress", "none", "-q"], capture_output=True)
    return p.returncode

def main():
    t0 = time.time()
    from distributed import LocalCluster, Client
    t_import = time.time()
    asbuilt, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    files = sys.argv[4:]
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(cluster)
    t_up = time.time()
    client.gather(client.map(noop, range(n)))
    t_noop = time.time()
    codes = client.gather(client.map(ingest, [asbuilt]*n, [out]*n, [n]*n, [files]*n, range(n)))
    t_job = time.time()
    client.close(); cluster.close()
    t_end = time.time()
    print(f"dask import {t_import-t0:.2f} start {t_up-t_import:.2f} noop-tasks {t_noop-t_up:.3f} job {t_job-t_noop:.2f} shutdown {t_end-t_job:.2f} total {t_end-t0:.2f} codes {codes}")

if __name__ == '__main__':
    main()
