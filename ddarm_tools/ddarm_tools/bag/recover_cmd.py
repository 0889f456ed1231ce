"""``ddarm_tools recover``: rebuild a valid bag from one a killed recorder left behind."""
from __future__ import annotations

import argparse
from pathlib import Path

from .recover import recover_bag
from .writer import COMPRESSIONS, WriterOptions


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand on the ``ddarm_tools`` dispatcher."""
    p = sub.add_parser("recover", help="recover a bag whose recorder was killed (no summary/metadata.yaml)",
                       description=run.__doc__)
    p.add_argument("source", type=Path, help="bag directory or .mcap file to recover")
    p.add_argument("--out", type=Path, help="new bag directory (default: <source>_recovered)")
    p.add_argument("--chunk-size-bytes", type=int, default=WriterOptions.chunk_size_bytes,
                   help="chunk size of the new bag (uncompressed bytes)")
    p.add_argument("--compression", choices=sorted(COMPRESSIONS), default=WriterOptions.compression)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Keep every complete chunk of SOURCE and write it as a new bag with summary and metadata.yaml."""
    source = args.source.resolve()
    bag = source.parent if source.is_file() else source
    out = args.out or bag.with_name(bag.name + "_recovered")
    report = recover_bag(source, out, WriterOptions(args.chunk_size_bytes, args.compression))
    state = "truncated" if report.truncated else "complete"
    print(f"recovered {report.message_count} messages from {report.chunks_kept} chunks of {report.source} "
          f"({state}; {report.chunks_damaged} damaged chunks skipped) into {report.bag_dir}")
    for topic, n in sorted(report.messages.items()):
        print(f"  {topic}: {n}")
    return 0
