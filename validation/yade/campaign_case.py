#!/usr/bin/python3.11
# One case of the paper campaign (cases/paper, issue 19 item 8) sheared in YADE through the plugin
# route (validation/yade/run_case.py) and judged against native round-off ensembles from the same
# consolidated state with `clump2d compare --ensembles`.
#
#   /usr/bin/python3.11 -m validation.yade.campaign_case --grains 150 --out DIR [--case high_p1]
#                       [--clump2d build/bin/clump2d] [--replicas 5] [--no-yade] [--no-plot]
#
# The case's own scene files (cases/paper/assembly_<series>.toml, <series>_prep.toml, <case>.toml)
# are copied with only these changes, so the model is the campaign's (chosen decomposition, Table 1
# contact and damping parameters, rates):
#   - [assembly] count = --grains (a YADE run of the 1000-grain case would take ~12 h: 25,600
#     spheres over 1.8 million shear steps), the assembly file and scene names;
#   - the consolidation run is the case's scene with shear_strain 1e-6 (it stops at the end of
#     stage 3; its state_2_consolidate.state is the common start);
#   - the shear scene starts at stage 4 with a fixed [scene] dt, the critical_timestep estimate on
#     the consolidated contacts (the campaign re-estimates dt every 1000 steps; a round-off ensemble
#     needs one dt that the replicas move by k ulps, validation/ensemble_check.py).
# The YADE run is the shear scene as it is, mapped by run_case.py: linear_spring becomes
# Law2_ScGeom_FrictPhys_CundallStrack (no granular-ratcheting correction), global_damping a PyRunner,
# and contact_dashpot is left out (--omit contact_dashpot: no term-by-term YADE twin with
# Cundall-Strack, run_case.py OMITTABLE). So two native ensembles are run from the state: A, the
# campaign's model, and B, YADE's term-by-term twin (yade_cundall_strack with
# avoid_granular_ratcheting = false, no contact dashpots). The comparisons: YADE against B (the engine
# check), YADE against A (what a user comparing with the campaign sees), each member of B against A
# (what the twin's two model differences change, judged against A's scatter). Tolerances:
# validation/tolerances/campaign_case_ensemble.toml (eps_a 0-20 %, dilation at 18 %).
# Writes DIR/comparison.json, DIR/compare_* (compare.md, PNGs) and DIR/curves.png. Every step that
# has its outputs is skipped on a re-run (the YADE run is the long one).
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
from validation import ensemble_check
from validation.clump2d_module import import_clump2d
from validation.yade.compare_particles import MODULE_DIR

clump2d = import_clump2d()

TOLERANCE = HERE.parent / "tolerances" / "campaign_case_ensemble.toml"
CASES = REPO / "cases" / "paper"


def replace_once(text: str, pattern: str, repl: str, what: str) -> str:
    new, n = re.subn(pattern, repl, text, count=1, flags=re.M)
    if n != 1:
        raise SystemExit("campaign_case: could not set %s" % what)
    return new


def drop_engine(text: str, typ: str) -> str:
    """The scene text without its [[engine]] block of type typ (exactly one)."""
    blocks = re.split(r"(?m)^(?=\[\[engine\]\]|\[[a-z]+\]\s*$)", text)
    keep = [b for b in blocks if not re.search(r'(?m)^type\s*=\s*"%s"' % re.escape(typ), b)]
    if len(keep) != len(blocks) - 1:
        raise SystemExit("campaign_case: expected one %s engine" % typ)
    return "".join(keep)


def set_in_engine(text: str, typ: str, key: str, value: str) -> str:
    """key = value in the [[engine]] block of type typ (replaced if written, else added)."""
    blocks = re.split(r"(?m)^(?=\[\[engine\]\]|\[[a-z]+\]\s*$)", text)
    hit = 0
    for i, b in enumerate(blocks):
        if re.search(r'(?m)^type\s*=\s*"%s"' % re.escape(typ), b):
            hit += 1
            if re.search(r"(?m)^%s\s*=" % key, b):
                b = re.sub(r"(?m)^%s\s*=.*$" % key, "%s = %s" % (key, value), b)
            else:
                b = re.sub(r'(?m)^(type\s*=\s*"%s".*)$' % re.escape(typ), r"\1\n%s = %s" % (key, value), b)
            blocks[i] = b
    if hit != 1:
        raise SystemExit("campaign_case: expected one %s engine" % typ)
    return "".join(blocks)


def member_stats(members: list[dict]) -> dict:
    """Mean and sample sd over an ensemble's runs of the paper's three numbers."""
    out = {}
    for k in ("phi_max_deg", "dilation_at_18", "phi_residual_deg"):
        v = [m[k] for m in members if m.get(k) is not None]
        mean = sum(v) / len(v)
        sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
        out[k] = {"mean": mean, "sd": sd, "n": len(v)}
    return out


def run(cmd, log):
    with open(log, "w") as f:
        r = subprocess.run([str(c) for c in cmd], stdout=f, stderr=subprocess.STDOUT)
    return r.returncode


def native_run(binary, scene, out, state=None, accept_invalid=False):
    if (out / "summary.json").exists():
        return out
    cmd = [binary, "run", scene, "--out", out, "--quiet"] + (["--from", state] if state else [])
    code = run(cmd, str(out) + ".log")
    if code != 0 and not (accept_invalid and code == 4):
        raise SystemExit("campaign_case: `%s` exited %d (log %s.log)" % (" ".join(map(str, cmd)), code, out))
    return out


def native_scenes(args, out, sc):
    """Natively, as the campaign: the assembly, the preparation (stages 1-2) and the consolidation
    (stage 3); then the shear scene (stage 4 at a fixed dt) and its YADE twin (the twin's law, no
    dashpot). Returns both scene files, the consolidated state and the dt."""
    series = args.case.split("_")[0]
    tag = "%s_n%d" % (args.case, args.grains)
    # 1. assembly, preparation (stages 1-2) and consolidation (stage 3) natively, as the campaign.
    csv = out / "assembly.csv"
    t = (CASES / ("assembly_%s.toml" % series)).read_text()
    t = replace_once(t, r"^count\s*=\s*\d+", "count = %d" % args.grains, "[assembly] count")
    t = replace_once(t, r'^name\s*=\s*".*"', 'name = "assembly_%s"' % tag, "[scene] name")
    (sc / "assembly.toml").write_text(t)
    if not csv.exists():
        if run([args.clump2d, "shapes", "assembly", sc / "assembly.toml", "--out", csv, "--svg", out / "assembly.svg"],
               out / "assembly.log") != 0:
            raise SystemExit("campaign_case: the assembly failed (%s)" % (out / "assembly.log"))

    def with_file(text, name):
        text = replace_once(text, r'^file\s*=\s*".*?"', 'file = "%s"' % csv, "[assembly] file")
        return replace_once(text, r'^name\s*=\s*".*"', 'name = "%s"' % name, "[scene] name")

    (sc / "prep.toml").write_text(with_file((CASES / ("%s_prep.toml" % series)).read_text(), "%s_prep_n%d" % (series, args.grains)))
    # The prep's token stage 3 ends after a few steps and is flagged invalid (exit 4), as in the campaign.
    prep = native_run(args.clump2d, sc / "prep.toml", out / "prep", accept_invalid=True)
    case_text = (CASES / ("%s.toml" % args.case)).read_text()
    cons_text = replace_once(with_file(case_text, tag + "_consolidate"), r"^shear_strain\s*=.*$", "shear_strain = 1e-6",
                             "shear_strain")
    (sc / "consolidate.toml").write_text(cons_text)
    cons = native_run(args.clump2d, sc / "consolidate.toml", out / "consolidate",
                      prep / "state_1_equilibrate.state")
    state = cons / "state_2_consolidate.state"
    if not json.loads((cons / "summary.json").read_text()).get("valid", False):
        raise SystemExit("campaign_case: the consolidation is not valid (%s)" % (cons / "summary.json"))

    # 2. the shear scenes: stage 4 from the consolidated state at a fixed dt.
    sim = clump2d.Simulation(str(sc / "consolidate.toml"), str(state), False)
    sim.setup()
    dt = float(sim.state()["dt"])
    shear = with_file(case_text, tag + "_shear")
    shear = drop_engine(shear, "critical_timestep")
    shear = set_in_engine(shear, "biaxial_protocol", "start_stage", '"shear"')
    shear = replace_once(shear, r"^\[scene\]\s*$", "[scene]\ndt = %r   # s: critical_timestep's estimate on the consolidated state" % dt,
                         "[scene] dt")
    full, bare = sc / "shear.toml", sc / "shear_yade_twin.toml"
    full.write_text(shear)
    twin = replace_once(drop_engine(shear, "contact_dashpot"), r'^type\s*=\s*"linear_spring".*$',
                        'type = "yade_cundall_strack"   # the law run_case.py maps linear_spring to\n'
                        'avoid_granular_ratcheting = false', "the law")
    bare.write_text(twin)
    return full, bare, state, dt


def run_yade(ydir, full, state):
    """The YADE shear of the full scene from the consolidated state (the dashpot left out), once."""
    if not (ydir / "summary.json").exists():
        env = dict(os.environ, CLUMP2D_PYTHON=MODULE_DIR)
        cmd = ["yade", "-n", "-j1", "-x", str(HERE / "run_case.py"), str(full), "--state", str(state),
               "--out", str(ydir), "--omit", "contact_dashpot"]
        t0 = time.time()
        with open(str(ydir) + ".log", "w") as f:
            r = subprocess.run(cmd, env=env, stdout=f, stderr=subprocess.STDOUT)
        if r.returncode != 0 or not (ydir / "summary.json").exists():
            raise SystemExit("campaign_case: the YADE shear failed (exit %d, log %s.log, %.0f s)"
                             % (r.returncode, ydir, time.time() - t0))


def print_summary(res):
    for ens, st in res["member_statistics"].items():
        print("campaign_case %s members: " % ens + ", ".join("%s %.4g +- %.2g" % (k, v["mean"], v["sd"]) for k, v in st.items()))
    for k in ("yade_vs_twin", "yade_vs_full"):
        if k in res:
            print("campaign_case %s: %s" % (k, ensemble_check.report_line(res[k])))
    for s in res["twin_vs_full"]:
        print("campaign_case twin_vs_full: " + ensemble_check.report_line(s))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--case", default="high_p1", help="campaign case (cases/paper/<case>.toml)")
    ap.add_argument("--grains", type=int, default=150)
    ap.add_argument("--out", required=True)
    ap.add_argument("--clump2d", default=str(REPO / "build" / "bin" / "clump2d"))
    ap.add_argument("--replicas", type=int, default=ensemble_check.REPLICAS)
    ap.add_argument("--no-yade", action="store_true", help="the native part only")
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args()
    out = Path(args.out).resolve()
    sc = out / "scenes"
    sc.mkdir(parents=True, exist_ok=True)
    full, bare, state, dt = native_scenes(args, out, sc)

    def ensemble(scene, label):
        ovs = [ensemble_check.replica_overrides(scene, k) for k in range(args.replicas)]
        dirs = []
        for k, ov in enumerate(ovs):
            s = ensemble_check.write_variant(scene, sc / ("%s_ulp%d.toml" % (label, k)), ov)
            dirs.append(native_run(args.clump2d, s, out / ("%s_ulp%d" % (label, k)), state))
        return dirs, ensemble_check.check_replicas(dirs, ovs)

    ens_full, sep_full = ensemble(full, "native")
    ens_bare, sep_bare = ensemble(bare, "native_yade_twin")

    res = {"case": args.case, "grains": args.grains, "dt_s": dt, "replicas": args.replicas,
           "tolerance": str(TOLERANCE.relative_to(REPO)),
           "native_separation": {"full": sep_full, "yade_twin": sep_bare}}

    def metrics(d):
        j = json.loads((Path(d) / "summary.json").read_text())
        return {k: j.get(k) for k in ("phi_max_deg", "eps_a_at_peak", "dilation_at_18", "phi_residual_deg", "valid",
                                      "eps_a_final", "servo_max_rel_error_shear_after_1pct", "steps")}

    res["native_full"] = [metrics(d) for d in ens_full]
    res["native_yade_twin"] = [metrics(d) for d in ens_bare]
    res["native_wall_time_s"] = [json.loads((Path(d) / "timing.json").read_text())["wall_time_s"]
                                 for d in ens_full + ens_bare]

    def judged(name, native_dirs, other):
        code, cj = ensemble_check.compare(args.clump2d, out / ("compare_" + name), native_dirs, other,
                                          "/usr/bin/python3.11", max_strain=0.2, plot=not args.no_plot,
                                          tolerance=TOLERANCE)
        return ensemble_check.summary(cj, other[0])

    # B against A: what the twin's model differences change, against the full model's scatter (B's
    # mean curve as one run would hide B's own scatter: each member of B is judged).
    res["twin_vs_full"] = [judged("twin%d_vs_full" % k, ens_full, ("twin%d" % k, d)) for k, d in enumerate(ens_bare)]
    if not args.no_yade:
        ydir = out / "yade"
        run_yade(ydir, full, state)
        from validation.yade import compare_assembly  # without_step0: YADE's row 0 carries its set-up forces
        rows = compare_assembly.without_step0(str(ydir), str(out / "yade_rows"))
        ysum = json.loads((ydir / "summary.json").read_text())
        res["yade"] = {k: ysum.get(k) for k in ("phi_max_deg", "eps_a_at_peak", "dilation_at_18", "phi_residual_deg",
                                                "eps_a_final", "wall_time_s", "dt_s", "stop_reason")}
        res["yade"]["same_dt"] = ysum.get("dt_s") == dt
        res["yade_mapping"] = ysum.get("yade_mapping", {})
        res["yade_vs_twin"] = judged("yade_vs_twin", ens_bare, ("yade", Path(rows)))
        res["yade_vs_full"] = judged("yade_vs_full", ens_full, ("yade", Path(rows)))
    # The compared peak of `compare --ensembles` is that of the ensemble's mean curve, which lies
    # below the members' mean peak when they peak at different strains (here by ~0.02 in sin phi),
    # so a single run's peak reads high against it. The members' own values are the unbiased yardstick:
    # mean and sd of each ensemble's phi_max, dilation at 18 % and residual, and where YADE falls.
    res["member_statistics"] = {name: member_stats(res[key]) for name, key in
                                (("full", "native_full"), ("yade_twin", "native_yade_twin"))}
    a, b = res["member_statistics"]["full"], res["member_statistics"]["yade_twin"]
    res["twin_minus_full_means"] = {k: {"difference": b[k]["mean"] - a[k]["mean"],
                                        "standard_error": math.hypot(a[k]["sd"], b[k]["sd"]) / math.sqrt(args.replicas)}
                                    for k in a}
    if "yade" in res:
        res["yade_in_member_sd"] = {
            ens: {k: (res["yade"][k] - st[k]["mean"]) / st[k]["sd"] if st[k]["sd"] > 0 else None for k in st}
            for ens, st in res["member_statistics"].items()}
    (out / "comparison.json").write_text(json.dumps(res, indent=2))
    print_summary(res)
    if not args.no_plot:
        plot(out, ens_full, ens_bare, out / "yade" if "yade" in res else None, res)


def plot(out, full, bare, ydir, res):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError:
        return
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))

    def curve(d):
        a = np.genfromtxt(Path(d) / "series.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
        m = (a["stage"] == "shear") & (a["step"] > 0)
        return 100 * a["eps_a"][m], np.degrees(np.arcsin(np.clip(a["sin_phi"][m], -1, 1))), 100 * a["eps_v"][m]

    for dirs, color, label in ((full, "C0", "clump2d, full model"), (bare, "C2", "clump2d, YADE's twin (Cundall-Strack, no dashpots)")):
        for k, d in enumerate(dirs):
            e, p, v = curve(d)
            ax[0].plot(e, p, color=color, lw=0.7, alpha=0.7, label=label if k == 0 else None)
            ax[1].plot(e, v, color=color, lw=0.7, alpha=0.7)
    if ydir is not None:
        e, p, v = curve(ydir)
        ax[0].plot(e, p, color="C1", lw=1.6, label="YADE 2023.02a (no contact dashpots)")
        ax[1].plot(e, v, color="C1", lw=1.6)
    ax[0].set_ylabel("mobilised friction angle (deg)")
    ax[1].set_ylabel("eps_v (%), dilation positive")
    for a in ax:
        a.set_xlabel("eps_a (%)")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.suptitle("%s, %d grains, sigma3 = 1 MPa: native round-off replicas (k ulps of dt) and YADE" % (
        res["case"], res["grains"]), fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "curves.png", dpi=150)


if __name__ == "__main__":
    main()
