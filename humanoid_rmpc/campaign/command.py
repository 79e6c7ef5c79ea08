"""``humanoid-rmpc campaign FILE --out DIR [--workers N | --scheduler ADDRESS]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from humanoid_rmpc.errors import ScenarioError


def add_campaign_command(sub) -> None:
    """The ``campaign`` subcommand of the command line."""
    campaign = sub.add_parser("campaign", help="run a robustness campaign (many runs) into DIR")
    campaign.add_argument("file", type=Path, help="campaign TOML (see campaigns/)")
    campaign.add_argument("--out", type=Path, required=True, help="output directory")
    campaign.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    campaign.add_argument("--scheduler", help="run on a Dask cluster: tcp://host:port")
    campaign.add_argument("--quiet", action="store_true", help="no progress bar, no table")


def campaign_command(args: argparse.Namespace) -> int:
    """Exit code 0 when every run has its row (whatever its outcome) and none is an error row;
    1 when some are missing (interrupted) or errors; 2 for a bad campaign file or option."""
    from humanoid_rmpc.campaign.driver import run_campaign
    from humanoid_rmpc.campaign.report import format_summary

    if args.workers is not None and args.scheduler is not None:
        raise ScenarioError("--workers", args.workers, "no --workers with --scheduler")
    summary = run_campaign(
        args.file, args.out, args.workers, args.scheduler, progress=not args.quiet
    )
    if not args.quiet:
        print(format_summary(summary))
        print(f"results: {args.out / 'results.parquet'}, summary: {args.out / 'summary.json'}")
    return 0 if summary["complete"] and summary["total"].get("errors", 0) == 0 else 1
