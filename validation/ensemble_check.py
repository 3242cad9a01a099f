#!/usr/bin/python3.11
"""Shared by the assembly-level cross-engine checks (validation/yade/compare_assembly.py,
validation/liggghts/assembly_check.py): a foreign run judged against a native self-scatter ensemble.

A sheared granular assembly is chaotic: two runs from the same state that differ only in round-off
follow the same curve for a few percent of axial strain and then separate. A single native run
against a single foreign run therefore moves whenever native round-off moves (summation order,
threads, Verlet rebuild timing), although nothing physical changed. Here the native side is an
ensemble of replicas from the same state that differ only in round-off, and the foreign run is
compared with `clump2d compare --ensembles` (standalone/cli/compare_command.cpp,
validation/README_compare.md) against the ensemble mean, each absolute bound widened by
band_sigma x the native sd (tolerance file validation/tolerances/assembly_ensemble.toml).

The round-off perturbation: [scene] dt moved by k = 0 .. 4 units in the last place, a 1e-16
relative change, the smallest a double can make (physically nothing changes; the chaos of the
sheared packing does the rest). No engine code is involved: the scene is copied with the value
written. Two guards make sure the ensemble measured something (check_replicas): every replica must
report exactly the dt it was given (summary.json dt_s; with a critical_timestep engine, a --from
run keeps the dt its state saved, so the ulps never reached the runs of c1806a7 and the five
replicas came out bit-identical), and the replicas must not be identical (a zero native sd would
leave the issue's bounds unwidened for a reason that has nothing to do with physics); the strain
at which they separate is reported. A scene that computes dt (critical_timestep) is refused: k = 0
would keep the state's dt and k > 0 recompute it, a real change of dt, not round-off.
(verlet_collider skin_factor was tried first, as an exact Verlet list at every skin changes only
the pair order and rebuild steps; from one of the consolidated states measured, skins 0.15 ... 0.4
gave five bit-identical shear runs.)

A negative control (e.g. mu 0.5 -> 0.3, a physical change) runs the same comparison and must fail.
"""
from __future__ import annotations

import bisect
import csv
import json
import math
import re
import subprocess
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
TOLERANCE = HERE / "tolerances" / "assembly_ensemble.toml"

# Native replicas: the time step moved by k = 0 .. REPLICAS - 1 units in the last place.
REPLICAS = 5

# Two replicas have separated where their sin(phi) differ by this much (a tenth of the issue's
# 0.02 peak bound): reported, not judged.
SEPARATED = 0.002


class EnsembleError(SystemExit):
    """The ensemble cannot measure the native scatter (a perturbation that did not reach the runs)."""


def ulps(x: float, k: int) -> float:
    """x moved by k units in the last place (k >= 0: upwards)."""
    for _ in range(k):
        x = math.nextafter(x, math.inf)
    return x


def replica_overrides(scene: Path, k: int) -> dict[str, dict[str, float]]:
    """Replica k of a scene: its [scene] dt moved by k ulps."""
    data = tomllib.loads(Path(scene).read_text())
    if any(e.get("type") == "critical_timestep" for e in data.get("engine", [])):
        raise EnsembleError("ensemble_check: %s lists critical_timestep: run --from a state, replica 0 would keep the "
                            "state's dt and the others recompute it (a real change of dt, not round-off); give "
                            "[scene] dt instead" % scene)
    if "dt" not in data.get("scene", {}):
        raise EnsembleError("ensemble_check: %s gives no [scene] dt to move" % scene)
    return {"scene": {"dt": ulps(float(data["scene"]["dt"]), k)}}


def check_replicas(dirs: list[Path], overrides: list[dict[str, dict[str, float]]]) -> dict:
    """Refuses an ensemble that cannot have measured round-off scatter, and says where it separates.

    Each replica's summary.json must report exactly the dt its scene was given, and the replicas'
    series must not all be identical. Returns {separation_eps_a: the first axial strain at which two
    replicas' sin(phi) differ by more than SEPARATED (None: never), max_abs_d_sin_phi}."""
    curves = []
    for d, ov in zip(dirs, overrides):
        want = ov["scene"]["dt"]
        got = json.loads((Path(d) / "summary.json").read_text()).get("dt_s")
        if got != want:
            raise EnsembleError("ensemble_check: replica %s ran with dt %r s, not the %r s its scene gives: the "
                                "perturbation did not reach the run" % (d, got, want))
        curves.append(shear_sin_phi(Path(d)))
    first = curves[0]
    if all(len(c[0]) == len(first[0]) and all(a == b for a, b in zip(c[1], first[1])) for c in curves[1:]):
        raise EnsembleError("ensemble_check: the %d replicas' sin(phi) series are identical: the perturbation did not "
                            "change the runs, so the ensemble measured no scatter" % len(curves))
    sep, dmax = None, 0.0
    for i in range(len(curves)):
        for j in range(i + 1, len(curves)):
            (ea, sa), (eb, sb) = curves[i], curves[j]
            gaps = [(e, abs(x - y)) for e, x in zip(ea, sa) if (y := interp(eb, sb, e)) is not None]
            dmax = max([dmax] + [g for _, g in gaps])
            first = next((e for e, g in gaps if g > SEPARATED), None)
            if first is not None and (sep is None or first < sep):
                sep = first
    return {"separation_eps_a": sep, "separated_at_d_sin_phi": SEPARATED, "max_abs_d_sin_phi": dmax}


def shear_sin_phi(d: Path) -> tuple[list[float], list[float]]:
    """(eps_a, sin_phi) of the shear-stage rows of d/series.csv, step 0 left out."""
    rows = list(csv.DictReader((d / "series.csv").open()))
    rows = [r for r in rows if r["stage"] == "shear" and float(r["step"]) > 0]
    return [float(r["eps_a"]) for r in rows], [float(r["sin_phi"]) for r in rows]


def interp(xs: list[float], ys: list[float], x: float) -> float | None:
    """Linear interpolation of ys(xs) (xs increasing) at x; None outside."""
    k = bisect.bisect_left(xs, x)
    if k < len(xs) and xs[k] == x:
        return ys[k]
    if k == 0 or k == len(xs):
        return None
    w = (x - xs[k - 1]) / (xs[k] - xs[k - 1])
    return ys[k - 1] + w * (ys[k] - ys[k - 1])


def write_variant(scene: Path, out: Path, overrides: dict[str, dict[str, float]]) -> Path:
    """Copies `scene` to `out` with parameters set: overrides = {block: {key: value}}, block an engine
    type or "scene" (the [scene] table). A key already written in the block is replaced, else inserted
    after the block's first line (`type = ...` / `[scene]`). Values are written with repr (exact
    round trip); the result is re-read with tomllib and checked bit for bit."""
    lines = Path(scene).read_text().splitlines()
    res, block, pending, anchor = [], None, {}, [0]

    def flush():
        # Keys of the block just closed that were not written in it: insert after its first line.
        for k, v in reversed(list(pending.items())):
            res.insert(anchor[0] + 1, "%s = %r" % (k, float(v)))
        pending.clear()

    for line in lines:
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            flush()
            block = None
            if s == "[scene]" and "scene" in overrides:
                block = "scene"
                pending.update(overrides["scene"])
                res.append(line)
                anchor[0] = len(res) - 1
                continue
        m = re.match(r'type\s*=\s*"([^"]+)"', s)
        if m and m.group(1) in overrides and m.group(1) != "scene":
            block = m.group(1)
            pending.update(overrides[block])
            res.append(line)
            anchor[0] = len(res) - 1
            continue
        m = re.match(r"([A-Za-z_]+)\s*=", s)
        if block is not None and m and m.group(1) in pending:
            k = m.group(1)
            res.append("%s = %r" % (k, float(pending.pop(k))))
            continue
        res.append(line)
    flush()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(res) + "\n")
    data = tomllib.loads(out.read_text())
    for t, kv in overrides.items():
        tabs = [data.get("scene", {})] if t == "scene" else [e for e in data.get("engine", []) if e.get("type") == t]
        if len(tabs) != 1 or any(tabs[0].get(k) != float(v) for k, v in kv.items()):
            raise SystemExit("ensemble_check: could not set %s in %s of %s" % (kv, t, scene))
    return out


def compare(clump2d: str, out: Path, native: list[Path], other: tuple[str, Path], python: str,
            max_strain: float = 0.1, plot: bool = True, tolerance: Path = TOLERANCE) -> tuple[int, dict]:
    """`clump2d compare --ensembles` of the native replicas (label native) against one other run
    (label other[0]); returns (exit code, compare.json). Exit 1 = a widened bound failed."""
    cmd = [clump2d, "compare", "--ensembles", "--tolerance", str(tolerance), "--max-strain", str(max_strain),
           "--out", str(out), "--python", python]
    if not plot:
        cmd.append("--no-plot")
    cmd += ["native=%s" % d for d in native] + ["%s=%s" % (other[0], other[1])]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode not in (0, 1) or not (out / "compare.json").exists():
        raise SystemExit("clump2d compare failed (exit %d):\n%s%s" % (r.returncode, r.stdout, r.stderr))
    return r.returncode, json.loads((out / "compare.json").read_text())


def summary(cj: dict, other: str) -> dict:
    """The native self-scatter and the other-vs-native-mean differences with their widened limits."""
    groups = {g["label"]: g for g in cj["groups"]}
    nat = groups["native"]
    pairs = cj["pairs"]
    run_pairs = [p for p in pairs if p["kind"] == "run"]
    nat_members = set(nat["members"])
    nn = [p for p in run_pairs if p["a"] in nat_members and p["b"] in nat_members]
    ens = [p for p in pairs if p["kind"] == "ensemble"]
    if len(ens) != 1:
        raise SystemExit("ensemble_check: expected one ensemble pair, got %d" % len(ens))
    m = ens[0]
    checks = {c["key"]: c for c in m.get("checks", [])}
    return {
        "native_n": len(nat["members"]),
        "native_scatter": {
            "sd_sin_phi_peak": nat["sd"]["sin_phi_max"],
            "sd_eps_v_end": nat["sd"]["dilation"],
            "sd_eps_a_at_peak": nat["sd"]["eps_a_at_peak"],
            "rms_d_sin_phi_between_replicas_mean": sum(p["rms_d_sin_phi"] for p in nn) / len(nn),
            "rms_d_sin_phi_between_replicas_max": max(p["rms_d_sin_phi"] for p in nn),
            "max_abs_d_sin_phi_peak_between_replicas": max(abs(p["d_sin_phi_peak"]) for p in nn),
            "max_abs_d_eps_v_between_replicas": max(abs(p["d_dilation"]) for p in nn),
        },
        # Mean of the replicas' peaks; the compared peak is that of the mean curve (sin_phi_peak_a).
        "native_mean": {"sin_phi_peak_of_members": nat["mean"]["sin_phi_max"], "sin_phi_peak": m["sin_phi_peak_a"],
                        "eps_v_end": m["dilation_a"]},
        "other_values": {"sin_phi_peak": m["sin_phi_peak_b"], "eps_v_end": m["dilation_b"]},
        "other": other,
        "other_minus_native_mean": {
            "d_sin_phi_peak": m["d_sin_phi_peak"], "rms_d_sin_phi": m["rms_d_sin_phi"],
            "d_eps_v_end": m["d_dilation"], "max_abs_d_sin_phi": m["max_abs_d_sin_phi"],
            "inside_band_sin_phi": m["inside_band_sin_phi"], "inside_band_eps_v": m["inside_band_eps_v"],
        },
        # Each check: |value| against the absolute bound widened by band_sigma x the native sd.
        "checks": {k: {"value": c["value"], "widened_limit": c["limit"], "bound": cj["tolerance"][k], "pass": c["pass"]}
                   for k, c in checks.items()},
        "band_sigma": cj["settings"]["band_sigma"],
        "verdict": m["verdict"],
        "failed": [k for k, c in checks.items() if not c["pass"]],
    }


def report_line(s: dict) -> str:
    sc, d, c = s["native_scatter"], s["other_minus_native_mean"], s["checks"]
    lim = lambda k: c[k]["widened_limit"] if k in c else float("nan")
    return ("native self-scatter (n=%d): sd sin_phi_peak %.4f, RMS between replicas %.4f (max %.4f), sd eps_v %.5f | "
            "%s - native mean: d sin_phi_peak %+.4f (<= %.4f), RMS %.4f (<= %.4f), d eps_v %+.5f (<= %.5f) -> %s%s" % (
                s["native_n"], sc["sd_sin_phi_peak"], sc["rms_d_sin_phi_between_replicas_mean"],
                sc["rms_d_sin_phi_between_replicas_max"], sc["sd_eps_v_end"], s["other"], d["d_sin_phi_peak"],
                lim("peak_sin_phi"), d["rms_d_sin_phi"], lim("rms_sin_phi"), d["d_eps_v_end"], lim("dilation"),
                s["verdict"], (" (failed: " + ", ".join(s["failed"]) + ")") if s["failed"] else ""))
