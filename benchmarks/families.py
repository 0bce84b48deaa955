"""Time to draw one layout of each world family (30 x 50), against ``generated:S``.

Each family's layout of seeds ``0 .. N - 1`` is drawn once (redraws included, the
check of every layout too); prints the mean and the slowest per family. Goal: well
under 0.5 s a layout.

Run: ``.venv/bin/python benchmarks/families.py [--seeds N]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

from attentional.world.families import FAMILIES
from attentional.world.layout import Layout, generated_layout


def seconds_per_layout(make: Callable[[int], Layout], seeds: int) -> tuple[float, float]:
    """Mean and largest seconds of ``make(seed)`` over seeds ``0 .. seeds - 1``."""
    times = []
    for seed in range(seeds):
        start = time.perf_counter()
        make(seed)
        times.append(time.perf_counter() - start)
    return sum(times) / len(times), max(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50, help="seeds per family")
    args = parser.parse_args()
    makers: dict[str, Callable[[int], Layout]] = {"generated:S": generated_layout}
    makers.update({name: family.layout for name, family in FAMILIES.items()})
    for name, make in makers.items():
        mean, worst = seconds_per_layout(make, args.seeds)
        print(f"{name:12} {1000 * mean:6.1f} ms a layout, at most {1000 * worst:6.1f} ms")


if __name__ == "__main__":
    main()
