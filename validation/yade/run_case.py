# Builds the YADE (2023.02a) twin of a clump2d scene and runs it, writing the same series.csv columns
# and summary.json keys as `clump2d run`.
#
#   yade -n -j1 -x validation/yade/run_case.py SCENE.toml --out DIR [--state FILE] [--steps N]
#                                              [--interval N] [--trajectory] [--stage shear] [--split]
#
# (--from is --state. A biaxial_protocol scene must start at the shear stage; --stage shear maps the
# shear stage of a four-stage scene from a consolidated state, --split runs the native four stages
# and then this shear: validation/split_route.py.)
#
# The scene is read twice: with tomllib (what the file says, to refuse what YADE cannot reproduce)
# and with the clump2d Python module (python/python_module.cpp), which returns the scene as the
# native engine builds it: element centres and radii, exact disc-union mass, centroid and polar
# inertia, engine parameters with defaults. Nothing geometric is recomputed here.
#
# Mapping (validation/README.md has the reasons and the measured differences):
#   slab thickness t = cell z-size (scene.thickness); spheres with the element radii in the plane
#   z = 0; one clump per grain (appendClumped), a plain sphere for one-element grains;
#   blockedDOFs = 'zXY' on the clump (members are ignored by NewtonIntegrator), z velocity 0;
#   clump mass = rho A t, inertia (I, I, I) with I = rho J t (J polar moment of the disc union);
#   member densities chosen so that YADE's sphere-mass centroid (the clump's reference point) is the
#   disc-union centroid; Ip2_FrictMat_FrictMat_FrictPhys(kn = kn t, ks = ks t), frictionAngle =
#   atan(mu); Law2_ScGeom_FrictPhys_CundallStrack (hertz_mindlin: FrictMat(young, poisson),
#   Ip2_FrictMat_FrictMat_MindlinPhys, Law2_ScGeom_MindlinPhys_Mindlin(preventGranularRatcheting));
#   Ig2_Sphere_Sphere_ScGeom with the law's avoid_granular_ratcheting; NewtonIntegrator(damping = lambda, gravity); the same dt.
#   Stress: -utils.getStress() (YADE: tension positive), equal to the 2-D stress since forces and
#   volume both scale with t. Per-unit-thickness outputs (energies) are YADE's values / t.
import sys
import os
import math
import json
import time
import random
import tomllib
from pathlib import Path

import numpy as np

from yade import *  # noqa: F401,F403  (O, Vector3, Matrix3, engines, ...)
from yade import utils

# Under `yade -x` __file__ is yade's launcher: locate this script through argv when it is the one run.
_HERE = os.path.dirname(os.path.abspath(sys.argv[0] if os.path.basename(sys.argv[0]) == "run_case.py" else __file__))
_REPO = os.path.dirname(os.path.dirname(_HERE))
# validation/'s one sys.path entry point: `yade -x` runs this file as a script (it has no `-m`), so
# the package it imports (validation.*) is found from here; every other driver is run as
# `python3 -m validation.<...>` with the repository on the path (validation/README.md, Package).
if _REPO not in sys.path:
    sys.path.insert(0, _REPO)
from validation import clump2d_module, formulas, split_route  # noqa: E402
from validation.clump2d_module import import_clump2d  # noqa: E402
from validation.yade.mapping import map_engine  # noqa: E402

# A private generator: utils.sphere() reseeds Python's global `random`, so nothing here may rely on
# it (nothing random is needed today; any future jitter must use RNG).
RNG = random.Random(12345)

# The native series.csv columns (run/result_schema.cpp), from the module.
COLUMNS = tuple(import_clump2d().series_columns())


# Effects a run may leave out on purpose (--omit; recorded in summary.json yade_mapping.omitted):
# contact_dashpot has no term-by-term YADE twin with Cundall-Strack (ViscElPhys is another law: its
# shear dashpot acts only while sticking and its cn is per material, not 2 zeta sqrt(m_eff kn) per
# pair). Whether leaving it out matters is for the caller to measure (validation/yade/campaign_case.py
# runs the campaign's model and YADE's term-by-term twin as native ensembles).
OMITTABLE = ("contact_dashpot",)


def parse_args(argv):
    args = {"scene": None, "out": None, "state": "", "steps": None, "interval": None, "trajectory": False,
            "stage": "", "split": False, "clump2d": "", "omit": []}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--omit":
            if i + 1 >= len(argv):
                raise SystemExit("run_case.py: --omit needs an engine type")
            args["omit"].append(argv[i + 1])
            i += 2
            continue
        if a in ("--out", "--state", "--from", "--steps", "--interval", "--stage", "--clump2d"):
            if i + 1 >= len(argv):
                raise SystemExit("run_case.py: %s needs a value" % a)
            args["state" if a == "--from" else a[2:]] = argv[i + 1]
            i += 2
            continue
        if a == "--trajectory":
            args["trajectory"] = True
        elif a == "--split":
            args["split"] = True
        elif a.startswith("--"):
            raise SystemExit("run_case.py: unknown option %s (valid: --out --state/--from --steps --interval "
                             "--trajectory --stage shear --split --clump2d --omit)" % a)
        else:
            args["scene"] = a
        i += 1
    if not args["scene"] or not args["out"]:
        raise SystemExit("usage: yade -n -j1 -x validation/yade/run_case.py SCENE.toml --out DIR "
                         "[--state FILE] [--steps N] [--interval N] [--trajectory] [--stage shear] [--split] "
                         "[--omit ENGINE]...")
    if args["stage"] not in ("", "shear"):
        raise SystemExit("run_case.py: --stage takes 'shear' (the only biaxial stage mapped)")
    if args["stage"] and not args["state"]:
        raise SystemExit("run_case.py: --stage shear needs the consolidated state (--state / --from)")
    for k in args["omit"]:
        if k not in OMITTABLE:
            raise SystemExit("run_case.py: --omit takes %s (an effect YADE cannot reproduce term by term, left "
                             "out on purpose and recorded in summary.json), not '%s'" % (", ".join(OMITTABLE), k))
    for k in ("steps", "interval"):
        if args[k] is not None:
            args[k] = int(args[k])
    return args


def route_command():
    """This route as a command (validation/split_route.py prints and runs it)."""
    return ["yade", "-n", "-j1", "-x", os.path.join(_HERE, "run_case.py")]


def find_clump2d(explicit):
    for cand in (explicit, os.environ.get("CLUMP2D_BIN", ""), os.path.join(_REPO, "build", "bin", "clump2d")):
        if cand and os.access(cand, os.X_OK):
            return cand
    return "clump2d"


def centroid_weights(p, c, w0):
    """Non-negative member weights w (sum 1) with sum w_i p_i = c, as close as possible to w0.

    YADE puts a clump's reference point at the mass centroid of its member spheres; giving member i
    the mass w_i makes that point the disc-union centroid c. Least-squares projection of w0 onto
    the affine constraint, with an active set keeping every weight >= 2 % of its w0 (so that no
    member gets a zero density). Returns (w, residual offset in m)."""
    n = len(w0)
    w0 = np.asarray(w0, float) / np.sum(w0)
    if n == 1:
        return w0, float(np.hypot(*(p[0] - c)))
    floor = 0.02 * w0
    free = np.ones(n, bool)
    w = w0.copy()
    for _ in range(n + 1):
        a = np.vstack([(p[:, 0] - c[0]), (p[:, 1] - c[1]), np.ones(n)])  # A w = (0, 0, 1)
        b = np.array([0.0, 0.0, 1.0]) - a[:, ~free] @ floor[~free]
        af = a[:, free]
        # Minimise |w_f - w0_f| subject to af w_f = b.
        lam = np.linalg.lstsq(af @ af.T, b - af @ w0[free], rcond=None)[0]
        wf = w0[free] + af.T @ lam
        w = floor.copy()
        w[free] = wf
        low = free & (w < floor)
        if not low.any():
            break
        free &= ~low
        w[~free] = floor[~free]
    w = np.maximum(w, floor)
    w /= w.sum()
    offset = float(np.hypot(*(w @ p - c)))
    return w, offset


class YadeCase:
    route_command = staticmethod(route_command)  # for a refusal naming this route (mapping.py)

    def __init__(self, scene_path, state_path="", stage="", out="", omit=()):
        self.clump2d = import_clump2d()
        self.path = os.path.abspath(scene_path)
        with open(self.path, "rb") as f:
            self.raw = tomllib.load(f)
        # setup=True lets a critical_timestep engine fix dt exactly as the native run does.
        self.sc = self.clump2d.read_scene(self.path, state=state_path, setup=True)
        self.t = float(self.sc["thickness"])
        self.mapping = {"thickness_m": self.t, "notes": []}
        self.grain_body = []     # YADE body id of each grain (clump or sphere)
        self.member_grain = {}   # YADE body id of a member sphere -> grain index
        self.element_body = {}   # native element index -> YADE sphere body id
        self.ori0 = []
        self.protocol = None
        self.stage_override, self.out = stage, out
        self.omit = tuple(omit)
        self._check_engines()

    # ---- engines ---------------------------------------------------------------------------
    def _check_engines(self):
        self.law = None
        self.damping = 0.0
        self.global_alpha = 0.0
        self.viscous_dissipation = 0.0   # J (slab), booked by the global damping runner
        self.gravity = (0.0, 0.0)
        self.mapping["omitted"] = []
        listed = {e["type"] for e in self.sc["engines"]}
        for k in self.omit:
            if k not in listed:
                raise SystemExit("run_case.py: --omit %s but the scene lists no such engine" % k)
        for e in self.sc["engines"]:
            typ, prm = e["type"], e["params"]
            if typ in self.omit:
                self.mapping["omitted"].append(typ)
                self.mapping["notes"].append("%s left out (--omit): not simulated in YADE" % typ)
                continue
            map_engine(self, typ, prm)
        if self.law is None:
            raise SystemExit("run_case.py: the scene lists no contact law")
        if self.sc["walls"]:
            raise SystemExit("run_case.py: walls are not mapped to YADE (use a periodic cell or free grains)")

    # ---- bodies ----------------------------------------------------------------------------
    def build(self):
        sc, t = self.sc, self.t
        O.reset()
        typ, prm = self.law
        mu = float(prm["mu"])
        fric = math.atan(mu)
        el = sc["elements"]
        cell = sc["cell"]
        if cell["periodic"]:
            h = cell["h"]
            O.periodic = True
            O.cell.hSize = Matrix3(h[0][0], h[0][1], 0, h[1][0], h[1][1], 0, 0, 0, t)
            rmax = float(np.max(el["r"]))
            if t <= 2.0 * rmax:
                raise SystemExit("run_case.py: thickness %g m must exceed the largest element diameter %g m "
                                 "(z-images would touch)" % (t, 2 * rmax))
        self._build_bodies(typ, prm, fric)

        agr = bool(prm.get("avoid_granular_ratcheting", 1.0)) if typ != "linear_spring" else False
        self.mapping.update({"frictionAngle_rad": fric, "avoidGranularRatcheting": agr, "damping": self.damping})
        if typ == "hertz_mindlin":
            # Spheres of the elements' radii in the slab of thickness t: YADE's forces are t times the
            # native per-unit-thickness ones, on t times the masses (plugin/hertz_mindlin.hpp).
            self.mapping.update({"young_Pa": float(prm["young"]), "poisson": float(prm["poisson"])})
            self.ip2 = Ip2_FrictMat_FrictMat_MindlinPhys()
            self.law2 = Law2_ScGeom_MindlinPhys_Mindlin(preventGranularRatcheting=agr)
        else:
            kn, ks = float(prm["kn"]) * t, float(prm["ks"]) * t
            self.mapping.update({"kn_yade_N_per_m": kn, "ks_yade_N_per_m": ks})
            self.ip2 = Ip2_FrictMat_FrictMat_FrictPhys(kn=kn, ks=ks)
            self.law2 = Law2_ScGeom_FrictPhys_CundallStrack()
        engines = [
            ForceResetter(),
            InsertionSortCollider([Bo1_Sphere_Aabb()]),
            InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=agr)], [self.ip2], [self.law2]),
        ]
        if self.protocol is not None:
            from validation.yade.biaxial_yade import make_protocol
            self.protocol_driver = make_protocol(self, self.protocol)
            engines += self.protocol_driver.engines()
        if self.global_alpha > 0.0:
            from validation.yade.yade_global_damping import global_damping_runner
            engines.append(global_damping_runner(self))
        engines.append(NewtonIntegrator(damping=self.damping,
                                        gravity=Vector3(self.gravity[0], self.gravity[1], 0.0), label="newton"))
        O.engines = engines
        O.dt = float(sc["dt"])
        if cell["periodic"]:
            L = cell["velocity_gradient"]
            O.cell.velGrad = Matrix3(L[0][0], L[0][1], 0, L[1][0], L[1][1], 0, 0, 0, 0)
        self._transfer_contacts()
        O.trackEnergy = True
        self.stage = sc.get("stage", "run")
        self.h_ref = None
        if cell["periodic"]:
            self.ref_size = (O.cell.hSize[0, 0], O.cell.hSize[1, 1])
        else:
            self.ref_size = None

    def _build_bodies(self, typ, prm, fric):
        """One clump per grain (a plain sphere for one element), masses and inertias of the slab,
        blocked freedoms and the native velocities; the offsets of YADE's reference points."""
        sc, t = self.sc, self.t
        el, gr = sc["elements"], sc["grains"]
        offsets = []
        mats = {}
        for g in range(len(gr["mass"])):
            e0, ne = int(gr["first_element"][g]), int(gr["element_count"][g])
            idx = range(e0, e0 + ne)
            p = np.array([[el["x"][i], el["y"][i]] for i in idx])
            r = np.array([el["r"][i] for i in idx])
            c = np.array([gr["x"][g], gr["y"][g]])
            w, off = centroid_weights(p, c, r ** 3)
            offsets.append(off)
            spheres = []
            for k, i in enumerate(idx):
                rho_i = w[k] * gr["mass"][g] * t / (4.0 / 3.0 * math.pi * r[k] ** 3)
                key = round(rho_i, 6)
                if key not in mats:
                    # young/poisson matter to hertz_mindlin only (FrictPhys takes kn, ks as given)
                    young, poisson = (float(prm["young"]), float(prm["poisson"])) if typ == "hertz_mindlin" else (1e9, 0.5)
                    mats[key] = O.materials.append(FrictMat(density=rho_i, frictionAngle=fric, young=young,
                                                            poisson=poisson))
                spheres.append(utils.sphere((float(p[k, 0]), float(p[k, 1]), 0.0), float(r[k]), material=mats[key]))
            if ne == 1:
                bid = O.bodies.append(spheres[0])
                members = [bid]
            else:
                bid, members = O.bodies.appendClumped(spheres, discretization=0)
            for k, m in enumerate(members):
                self.member_grain[m] = g
                self.element_body[e0 + k] = m
            b = O.bodies[bid]
            b.state.mass = float(gr["mass"][g]) * t
            inertia = float(gr["inertia"][g]) * t
            b.state.inertia = Vector3(inertia, inertia, inertia)
            blocked = "zXY"
            if int(gr["blocked"][g]) & 1:
                blocked += "x"
            if int(gr["blocked"][g]) & 2:
                blocked += "y"
            if int(gr["blocked"][g]) & 4:
                blocked += "Z"
            b.state.blockedDOFs = blocked
            # The native state holds fluctuation velocities; YADE stores total ones, but its
            # NewtonIntegrator adds (velGrad - prevVelGrad) x to every velocity each step, and
            # prevVelGrad starts at 0: giving the fluctuation here, the first step adds L x.
            b.state.vel = Vector3(float(gr["vx"][g]), float(gr["vy"][g]), 0.0)
            b.state.angVel = Vector3(0.0, 0.0, float(gr["omega"][g]))
            self.grain_body.append(bid)
            self.ori0.append(Quaternion(b.state.ori))
        self.offsets = np.array(offsets)
        pos_err = [math.hypot(O.bodies[b].state.pos[0] - gr["x"][g], O.bodies[b].state.pos[1] - gr["y"][g])
                   for g, b in enumerate(self.grain_body)]
        self.mapping["reference_point_offset_max_m"] = float(np.max(pos_err))
        self.mapping["reference_point_offset_max_rel_radius"] = float(np.max(pos_err) / np.min(el["r"]))
        self.mapping["weights_residual_max_m"] = float(np.max(self.offsets))

    def _transfer_contacts(self):
        """Starts YADE with the native tangential forces of a loaded state.

        One step of [ForceResetter, collider, InteractionLoop] creates the interactions of the
        overlapping pairs without moving anything; their shear forces are then overwritten with the
        native ones (world frame; YADE's shearForce is the force on id2, the native one the force on
        element b) and the step counter is reset. Without a state (fresh scene) nothing is done."""
        pr = self.sc.get("pairs")
        if pr is None or not np.any(pr["touching"]):
            self.mapping["contacts_transferred"] = 0
            return
        engines = O.engines
        dt = O.dt
        # The collider needs a NewtonIntegrator in the list; with dt = 0 it moves nothing (and the
        # shear increments v dt are zero) but takes over velGrad, adding L x to the velocities.
        O.engines = engines[:3] + [e for e in engines if isinstance(e, NewtonIntegrator)]
        O.dt = 0.0
        O.step()
        O.dt = dt
        n, missing = 0, 0
        for k in np.nonzero(pr["touching"])[0]:
            ba, bb = self.element_body[int(pr["a"][k])], self.element_body[int(pr["b"][k])]
            i = O.interactions[ba, bb] if O.interactions.has(ba, bb) else None
            if i is None or not i.isReal:
                missing += 1
                continue
            # Native forces are per unit thickness (N/m): the slab carries t times them.
            sgn = (1.0 if i.id2 == bb else -1.0) * self.t
            i.phys.shearForce = Vector3(sgn * float(pr["shear_x"][k]), sgn * float(pr["shear_y"][k]), 0.0)
            n += 1
        O.engines = engines
        O.resetTime()
        O.trackEnergy = True
        self.mapping["contacts_transferred"] = n
        self.mapping["contacts_separated_before_transfer"] = missing

    # ---- observation -----------------------------------------------------------------------
    def theta(self, g):
        b = O.bodies[self.grain_body[g]]
        q = b.state.ori * self.ori0[g].conjugate()
        m = q.toRotationMatrix()
        return float(self.sc["grains"]["theta"][g]) + math.atan2(m[1, 0], m[0, 0])

    def observe(self):
        t = self.t
        row = dict.fromkeys(COLUMNS, 0.0)
        row["step"] = O.iter
        row["time"] = O.time
        row["stage"] = self.stage
        row["dt"] = O.dt
        periodic = O.periodic
        area = 0.0
        if periodic:
            hs = O.cell.hSize
            w, hgt, area = formulas.cell_size(hs[0, 0], hs[0, 1], hs[1, 0], hs[1, 1])
            s = utils.getStress()
            row.update(formulas.shear_row(-s[0, 0], -s[1, 1], -0.5 * (s[0, 1] + s[1, 0]), w, hgt, self.ref_size,
                                          area))
            row["solid_fraction"] = float(np.sum(self.sc["grains"]["area"])) / area
        # Contacts: coordination (distinct grain pairs), elastic energy, unbalanced force ratio.
        pairs = set()
        elastic = 0.0
        fsum, nc = 0.0, 0
        maxov = 0.0
        for i in O.interactions:
            if not i.isReal:
                continue
            ga, gb = self.member_grain.get(i.id1), self.member_grain.get(i.id2)
            if ga is None or gb is None:
                continue
            pairs.add((min(ga, gb), max(ga, gb)))
            fn, fs = i.phys.normalForce, i.phys.shearForce
            elastic += 0.5 * (fn.squaredNorm() / i.phys.kn + fs.squaredNorm() / i.phys.ks)
            fsum += math.sqrt(fn.squaredNorm() + fs.squaredNorm())
            nc += 1
            rmin = min(i.geom.refR1, i.geom.refR2)
            maxov = max(maxov, i.geom.penetrationDepth / rmin)
        ng = len(self.grain_body)
        row["coordination"] = 2.0 * len(pairs) / ng if ng else 0.0
        row["elastic"] = elastic / t
        row["max_overlap_ratio"] = maxov
        kin, fnet = 0.0, 0.0
        L = O.cell.velGrad if periodic else None
        for g, bid in enumerate(self.grain_body):
            st = O.bodies[bid].state
            v = st.vel - L * st.pos if periodic else st.vel
            kin += 0.5 * st.mass * (v[0] ** 2 + v[1] ** 2) + 0.5 * st.inertia[2] * st.angVel[2] ** 2
            f = O.forces.f(bid, sync=True)
            fnet += math.hypot(f[0], f[1])
        row["kinetic"] = kin / t
        row["unbalanced"] = (fnet / ng) / (fsum / nc) if nc and fsum > 0 else 0.0
        en = dict(O.energy.items())
        row["friction_dissipation"] = en.get("plastDissip", 0.0) / t
        row["local_damping_dissipation"] = en.get("nonviscDamp", 0.0) / t
        row["viscous_dissipation"] = self.viscous_dissipation / t
        row["gravity_work"] = -en.get("gravWork", 0.0) / t
        row["boundary_work"] = float("nan")
        row["energy_error"] = float("nan")
        return row

    def grain_state(self):
        out = []
        for g, bid in enumerate(self.grain_body):
            st = O.bodies[bid].state
            v = st.vel - O.cell.velGrad * st.pos if O.periodic else st.vel
            out.append((g, st.pos[0], st.pos[1], self.theta(g), v[0], v[1], st.angVel[2]))
        return out

    # ---- run -------------------------------------------------------------------------------
    def run(self, out_dir, steps=None, interval=None, trajectory=False):
        os.makedirs(out_dir, exist_ok=True)
        sc = self.sc
        # As the native runner: `steps` more steps from where the scene (or a --from state) starts.
        steps = int(sc["steps"]) if steps is None else steps
        interval = int(sc["output_interval"]) if interval is None else interval
        rows, traj = [], []
        t0 = time.time()
        start = O.iter
        self.stop_reason = "step limit"

        def record():
            if rows and rows[-1]["step"] == O.iter:
                return
            if self.protocol is not None:
                self.stage = self.protocol_driver.stage_name()
            rows.append(self.observe())
            if trajectory:
                traj.extend((O.iter, O.time) + s for s in self.grain_state())
            if self.protocol is not None and self.protocol_driver.done():
                self.stop_reason = self.protocol_driver.stop_reason()
                O.pause()

        # The recorder runs first in the engine list, so at O.iter = k it sees the state after k
        # steps and the forces of step k (not yet reset): the native runner's row k. One O.run call
        # (O.run per row costs ~40 ms of start/stop).
        import __main__  # PyRunner commands run in the namespace of yade's __main__
        __main__._run_case_record = record
        O.engines = [PyRunner(command="_run_case_record()", iterPeriod=interval, label="recorder")] + O.engines
        record()
        O.run(steps, True)
        record()
        stop_reason = self.stop_reason
        wall = time.time() - t0
        self.write(out_dir, rows, traj, wall, stop_reason)
        return rows

    def write(self, out_dir, rows, traj, wall, stop_reason):
        def fmt(v):
            return v if isinstance(v, str) else ("%d" % v if isinstance(v, int) else "%.10g" % v)
        tmp = os.path.join(out_dir, ".series.csv.partial")
        with open(tmp, "w") as f:
            f.write(",".join(COLUMNS) + "\n")
            for r in rows:
                f.write(",".join(fmt(r[c]) for c in COLUMNS) + "\n")
        os.replace(tmp, os.path.join(out_dir, "series.csv"))
        if traj:
            with open(os.path.join(out_dir, "trajectory.csv"), "w") as f:
                f.write("step,time,grain,x,y,theta,vx,vy,omega\n")
                for r in traj:
                    f.write("%d,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n" % r)
        sc = self.sc
        last = rows[-1]
        j = {
            "scene": sc["name"], "scene_file": sc["scene_file"], "case_sha256": sc["case_sha256"],
            "seed": sc["seed"], "version": "yade " + _yade_version(), "steps": O.iter, "time_s": O.time,
            "dt_s": O.dt, "wall_time_s": wall, "grains": len(self.grain_body), "elements": len(sc["elements"]["r"]),
            "stop_reason": stop_reason, "pipeline": [str(type(e).__name__) for e in O.engines],
            "energy": {"boundary_work": None, "gravity_work": last["gravity_work"], "elastic": last["elastic"],
                       "kinetic": last["kinetic"], "friction_dissipation": last["friction_dissipation"],
                       "viscous_dissipation": 0.0, "local_damping_dissipation": last["local_damping_dissipation"],
                       "dashpot_dissipation": 0.0},
        }
        j.update(biaxial_results(rows))
        if self.protocol is not None:
            j.update(self.protocol_driver.summary())
            clump2d_module.mark_lateral_stress(j, j.get("servo_mean_rel_error_shear"), j.get("servo_max_rel_error_shear"))
        # Read back what Ip2_FrictMat_FrictMat_FrictPhys(kn, ks) gave a contact (expect kn t, ks t).
        for i in O.interactions:
            if i.isReal:
                self.mapping["phys_kn_sample"] = i.phys.kn
                self.mapping["phys_ks_sample"] = i.phys.ks
                self.mapping["phys_tan_friction_sample"] = i.phys.tangensOfFrictionAngle
                break
        j["yade_mapping"] = self.mapping
        with open(os.path.join(out_dir, "summary.json.tmp"), "w") as f:
            json.dump(j, f, indent=2)
            f.write("\n")
        os.replace(os.path.join(out_dir, "summary.json.tmp"), os.path.join(out_dir, "summary.json"))


def biaxial_results(rows):
    """The same peak / dilation / residual keys as the native runner, by its own function."""
    return clump2d_module.shear_results(rows)


def _yade_version():
    try:
        import yade.config
        return yade.config.version
    except Exception:  # noqa: BLE001
        return "unknown"


def main():
    args = parse_args(sys.argv[1:])
    if args["split"]:
        sys.exit(split_route.run("yade", route_command(), Path(os.path.abspath(args["scene"])),
                                 Path(os.path.abspath(args["out"])), find_clump2d(args["clump2d"])))
    case = YadeCase(args["scene"], args["state"], args["stage"], args["out"], args["omit"])
    case.build()
    case.run(args["out"], args["steps"], args["interval"], args["trajectory"])
    print("run_case.py: %s, %d steps, outputs in %s" % (case.sc["name"], O.iter, args["out"]))


# Under `yade -x` the script runs in yade's own namespace (__name__ is not "__main__"): run when
# this file is the script named on the command line, not when another script imports it.
if os.path.basename(sys.argv[0]) == "run_case.py":
    main()
