"""``python -m fopid.ray``: tuning studies on a Ray cluster from the command line.

    python -m fopid.ray reproduce --address HOST:PORT --out DIR [--seeds 5] [--plants paper,rapier]
                                  [--experiments circular,...] [--particles 40] [--iterations 60]
    python -m fopid.ray study --address HOST:PORT --out DIR --scenarios circular,doorway
                              [--seeds N] [--controllers fopid,pid] [--plants paper]
                              [--particles 40] [--iterations 60] [--evaluate-on-cluster]

``reproduce`` runs ``fopid reproduce``'s plan (the same defaults: seeds 0-4, both plants, all
five experiments, 40 x 60) and writes the same run directories and report
(``reproduction.md``, ``reproduction.json``); ``fopid reproduce --ray ADDRESS`` calls it; ``study`` writes ``study.md`` and
``study.json``. Without ``--address`` a local Ray cluster is started on this machine.
Rerunning a command resumes it. See :mod:`fopid.ray`.
"""

from __future__ import annotations

import argparse
import shlex
import sys

import ray

import fopid
from fopid import ray as fopid_ray


def _list(text: str) -> list:
    return [t for t in text.split(",") if t]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fopid.ray", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--address", help="the Ray cluster (ray.init address); default: start a local one")
    common.add_argument("--out", required=True, help="results directory, on a path every node sees")
    common.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 per cell (default 5)")
    common.add_argument("--plants", type=_list, default=["paper"],
                        help="comma-separated: paper, rapier (reproduce: both by default; study: also "
                             "own, each scenario's plant, its default)")
    common.add_argument("--particles", type=int, default=40, help="swarm size (paper Table 1: 40)")
    common.add_argument("--iterations", type=int, default=60, help="iterations (paper Table 1: 60)")
    common.add_argument("--threads", type=int, default=1, help="CPUs (evaluation threads) per task")
    common.add_argument("--max-retries", type=int, default=fopid_ray.DEFAULT_MAX_RETRIES,
                        help="retries of a task whose worker died")
    rep = sub.add_parser("reproduce", parents=[common], help="the paper's five experiments")
    rep.set_defaults(plants=["paper", "rapier"])
    rep.add_argument("--experiments", type=_list, default=None,
                     help="comma-separated subset of circular,linear,sinusoidal,bending,square")
    st = sub.add_parser("study", parents=[common], help="a grid of scenarios, seeds, controllers, plants")
    st.add_argument("--scenarios", type=_list, required=True, help="comma-separated names or TOML paths")
    st.add_argument("--controllers", type=_list, default=["fopid", "pid"], help="fopid, pid")
    st.add_argument("--evaluate-on-cluster", action="store_true",
                    help="also spread each tuning's evaluations over the cluster")
    st.set_defaults(plants=["own"])
    args = parser.parse_args(argv)

    ray.init(address=args.address, log_to_driver=False)
    try:
        budget = (args.particles, args.iterations)
        if args.command == "reproduce":
            command = "python -m fopid.ray " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
            fopid_ray.reproduce(args.out, seeds=args.seeds, plants=args.plants,
                                experiments=args.experiments, budget=budget,
                                threads=args.threads, max_retries=args.max_retries,
                                command=command)
            print(f"report: {args.out}/reproduction.md")
        else:
            plants = [None if p == "own" else p for p in args.plants]
            fopid_ray.study(args.scenarios, args.seeds, args.controllers, plants, budget,
                            out=args.out, threads=args.threads, max_retries=args.max_retries,
                            evaluate_on_cluster=args.evaluate_on_cluster)
            print(f"report: {args.out}/study.md")
    except (fopid.FopidError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
