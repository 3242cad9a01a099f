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

The round-off perturbation: the time step moved by k = 0 .. 4 units in the last place ([scene] dt,
or the critical_timestep safety factor when dt is computed): a 1e-16 relative change, the smallest
a double can make, so every replica changes in the last bit from the first step on and the chaos
does the rest; physically nothing changes. No engine code is involved: the scene is copied with the
value written. (verlet_collider skin_factor was tried first, as an exact Verlet list at every skin
changes only the pair order and rebuild steps; it is not reliable: from one of the consolidated
states measured, skins 0.15 ... 0.4 gave five bit-identical shear runs, an ensemble of sd 0.)

A negative control (e.g. mu 0.5 -> 0.3, a physical change) runs the same comparison and must fail.
"""
from __future__ import annotations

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


def ulps(x: float, k: int) -> float:
    """x moved by k units in the last place (k >= 0: upwards)."""
    for _ in range(k):
        x = math.nextafter(x, math.inf)
    return x


def replica_overrides(scene: Path, k: int) -> dict[str, dict[str, float]]:
    """Replica k of a scene: its time step moved by k ulps, through [scene] dt when the scene fixes
    dt, else through the critical_timestep engine's safety factor (dt = safety x estimate)."""
    data = tomllib.loads(Path(scene).read_text())
    if "dt" in data.get("scene", {}):
        return {"scene": {"dt": ulps(float(data["scene"]["dt"]), k)}}
    crit = [e for e in data.get("engine", []) if e.get("type") == "critical_timestep"]
    if len(crit) == 1 and "safety" in crit[0]:
        return {"critical_timestep": {"safety": ulps(float(crit[0]["safety"]), k)}}
    raise SystemExit("ensemble_check: %s fixes neither [scene] dt nor critical_timestep safety" % scene)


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
            max_strain: float = 0.1, plot: bool = True) -> tuple[int, dict]:
    """`clump2d compare --ensembles` of the native replicas (label native) against one other run
    (label other[0]); returns (exit code, compare.json). Exit 1 = a widened bound failed."""
    cmd = [clump2d, "compare", "--ensembles", "--tolerance", str(TOLERANCE), "--max-strain", str(max_strain),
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
