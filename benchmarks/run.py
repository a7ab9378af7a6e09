"""Run the heliafc speed benchmarks (same as ``heliafc bench``).

Usage: ``python benchmarks/run.py [--quick] [--out FILE.json] [--markdown] [--record FILE.md]``.
"""

from __future__ import annotations

import argparse
import sys

from heliafc.experiments.bench import add_arguments, main_bench


def main(argv: list[str] | None = None) -> int:
    """Parse the options and run the benchmarks; returns the exit code."""
    parser = argparse.ArgumentParser(prog="benchmarks/run.py", description=__doc__)
    add_arguments(parser)
    return main_bench(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
