#!/usr/bin/env python3
"""A campaign results directory made of two: every run of BASE, except the cases that OVERRIDE
ran again under a later stated rule (cases/paper/README.md, "The stiffness-level floor": only the
2 and 4 MPa cases change, so only they are re-run). The runs are linked, not copied, so that the
report reads the very files each run wrote; shapes/, assembly/ and compare/ come from BASE.

    combine_runs.py runs/paper_kappa_campaign --base runs/paper --override runs/paper_kappa \
        --cases cases/paper_kappa
    report.py runs/paper_kappa_campaign --cases cases/paper_kappa ...
"""
import argparse
import json
import os
import sys
from pathlib import Path


def link(target: Path, at: Path) -> None:
    if at.is_symlink() or at.exists():
        at.unlink()
    at.symlink_to(os.path.relpath(target.resolve(), at.parent.resolve()))


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--base", type=Path, required=True)
    ap.add_argument("--override", type=Path, required=True)
    ap.add_argument("--cases", type=Path, required=True, help="directory with the combined manifest.json")
    a = ap.parse_args(argv[1:])
    manifest = json.loads((a.cases / "manifest.json").read_text())
    (a.out / "runs").mkdir(parents=True, exist_ok=True)
    for d in ("shapes", "assembly", "compare"):
        if (a.base / d).exists():
            link(a.base / d, a.out / d)
    names = [c["name"] for c in manifest["cases"]] + [f"{s}_prep" for s in manifest.get("preps", {})]
    taken = {"base": [], "override": []}
    for name in names:
        over = a.override / "runs" / name
        src = over if (over / "summary.json").exists() or (over / "failure.json").exists() else a.base / "runs" / name
        if not src.exists():
            continue
        link(src, a.out / "runs" / name)
        taken["override" if src == over else "base"].append(name)
    (a.out / "combined.json").write_text(json.dumps({"base": str(a.base), "override": str(a.override), **taken},
                                                    indent=2) + "\n")
    print(f"combine_runs.py: {a.out}: {len(taken['override'])} runs from {a.override}, {len(taken['base'])} from {a.base}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
