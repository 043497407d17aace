"""One Monte Carlo study flown as Dask tasks, merged into the bytes one job writes.

Each task flies one shard of the study (``helictl.montecarlo(..., shard=(k, n), out=...)``,
the command line's ``--shard K/N``) into its own directory; the client then merges the
shard directories (``helictl.merge``, ``helictl merge``). Runs draw from (seed, run index)
alone, so the merged ``runs.csv`` and ``summary.json`` are byte for byte those of one job
flying every run, whatever the number of shards and workers.

By default the tasks run on a ``LocalCluster`` of worker processes on this machine; with
``--scheduler tcp://host:8786`` they run on an existing cluster, whose workers must have
helictl installed and see ``--out``'s parent directory (a shared file system).

    python examples/python/montecarlo_dask.py scenarios/montecarlo-paper.toml \\
        --runs 1000 --shards 8 --out study
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path
from typing import List, Optional

import helictl


def fly(
    scenario: str,
    runs: int,
    shards: int,
    out: Path,
    seed: int = 0,
    scheduler: Optional[str] = None,
    workers: int = 2,
    threads: int = 1,
) -> Path:
    """Flies the study on Dask and merges it into ``out``; returns ``out``."""
    from dask.distributed import Client, LocalCluster

    scenario = str(Path(scenario).resolve())
    parts = out.parent / f"{out.name}.shards"
    parts.mkdir(parents=True, exist_ok=True)
    dirs: List[str] = [str(parts / f"shard-{k}-of-{shards}") for k in range(1, shards + 1)]
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
    else:
        cluster, client = None, Client(scheduler)
    try:
        # Each task is helictl.montecarlo itself, which every worker imports (a function of
        # this file would reach workers by reference, and they do not have this file).
        futures = [
            client.submit(helictl.montecarlo, scenario, runs, seed=seed, shard=(k, shards),
                          out=d, threads=threads, pure=False)
            for k, d in enumerate(dirs, start=1)
        ]
        client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    helictl.merge(dirs, out)
    shutil.rmtree(parts)
    return out


def main(argv: Optional[List[str]] = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="scenario file with a [montecarlo] table")
    p.add_argument("--runs", type=int, required=True)
    p.add_argument("--shards", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, required=True, help="the merged study's directory")
    p.add_argument("--scheduler", help="address of a running scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    p.add_argument("--threads", type=int, default=1, help="threads per shard")
    a = p.parse_args(argv)
    out = fly(a.scenario, a.runs, a.shards, a.out, a.seed, a.scheduler, a.workers, a.threads)
    print(f"merged {a.shards} shards of {a.runs} runs into {out}")


if __name__ == "__main__":
    main()
