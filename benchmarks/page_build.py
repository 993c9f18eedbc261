"""Claim: the leaderboard page of the shipped records builds in at most 30 s on two cores from a cold
start (no cache), its figures drawn as inline SVG (:mod:`leaderboard.svg`); the matplotlib PNG
figures it drew before cost about 0.12 s each (2 min 5 s for the page, 34 MB).

Measured side by side in one run, each in a fresh process (nothing imported, no cache):

- ``build``: ``graspbench leaderboard build`` of the shipped records (``leaderboard/records``, 220
  records, four figures each) into a fresh folder;
- ``tables``: the same with ``figures=False`` (loading the records, the ranking, the tables);
- ``png``: matplotlib's figures (:func:`graspbench.harness.plots.plot_records`) for ``--sample``
  records (default 12), scaled to all of them: what the figures alone cost before.

    python benchmarks/page_build.py [--sample 12]

Last line: ``build_s=... tables_s=... png_all_est_s=... ratio_png_over_svg=... site_mb=...``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BOARD = ROOT / "leaderboard"


def _timed(code: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sample", type=int, default=12, help="records drawn with matplotlib (default 12)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        site = Path(tmp) / "site"
        build = _timed(
            f"from graspbench.cli.main import main; main(['leaderboard', 'build', '--leaderboard', {str(BOARD)!r}, "
            f"'--out', {str(site)!r}])"
        )
        size_mb = sum(f.stat().st_size for f in site.rglob("*") if f.is_file()) / 1e6
        tables = _timed(
            "from leaderboard.site import build_site, records_in; "
            f"build_site(records_in({str(BOARD / 'records')!r}), {str(Path(tmp) / 'tables')!r}, figures=False)"
        )
        count = sum(1 for _ in (BOARD / "records").rglob("*.json.gz"))
        records, pngs = str(BOARD / "records"), str(Path(tmp) / "png")
        png = _timed(
            "from leaderboard.site import records_in; from graspbench.harness.plots import plot_records; "
            f"rs = records_in({records!r}); step = max(1, len(rs) // {args.sample}); "
            f"[plot_records([r], {pngs!r} + f'/{{i}}') for i, r in enumerate(rs[::step][:{args.sample}])]"
        )
        # the sample's process also loads every record (as the builds do): subtract the tables' run as that floor
        png_each = max(png - tables, 0.0) / args.sample
        png_all = png_each * count
        svg_figures = max(build - tables, 1e-9)
    print(f"records {count}; build {build:.1f} s (tables alone {tables:.1f} s); site {size_mb:.1f} MB")
    print(f"matplotlib: {png_each:.2f} s a record's figures, about {png_all:.0f} s for all {count}")
    print(
        f"build_s={build:.1f} tables_s={tables:.1f} png_all_est_s={png_all:.0f} "
        f"ratio_png_over_svg={png_all / svg_figures:.0f} site_mb={size_mb:.1f} goal_build_s=30 met={build <= 30}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
