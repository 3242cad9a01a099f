# The YADE side of the native biaxial_protocol (standalone/protocols/biaxial_protocol.*), for run_case.py.
#
# Mapped: boundary = "periodic", start_stage = "shear" (the assembly-level cross-check starts both
# engines from the same consolidated native state). Compaction, equilibration and consolidation
# are not mapped: they are run once, natively (validation/yade/cases/assembly_prepare.toml).
#
# Shear stage: PeriTriaxController with stressMask = 1 (x stress-controlled), y strain-controlled
# at shear_rate (goal far beyond the end so that the rate stays constant), z fixed
# (maxStrainRate z = 0). The run stops when eps_a = -ln(Ly/Ly0) >= shear_strain, as natively.
#
# PeriTriaxController controls its own `stress`, which includes a predicted increment; the
# measured stress is utils.getStress() (clump-centroid branch vectors, the native definition; in
# 2023.02a ptc.stressTensor equals it exactly: ratio 1.0 in every check of the assembly test).
# Left alone, the controller holds the measured lateral stress ~0.1 % above sigma0 (max 0.19 %);
# every `correct_interval` steps the x goal gets an integral correction -0.5 (measured - goal)
# that removes this offset (then max 0.06 %).
import math

from yade import utils
# yade's names (O, Vector3, engine classes) live in the namespace `yade -x` runs scripts in.
from __main__ import O, Vector3, PeriTriaxController, PyRunner  # noqa: E402


class PeriodicShear:
    def __init__(self, case, prm, correct_interval=10):
        self.case = case
        if prm.get("boundary") != "periodic":
            raise SystemExit("biaxial_yade.py: only boundary = \"periodic\" is mapped to YADE")
        if prm.get("start_stage") != "shear":
            raise SystemExit("biaxial_yade.py: only start_stage = \"shear\" is mapped (consolidate natively and "
                             "pass the state with --state)")
        if not case.sc["cell"]["periodic"]:
            raise SystemExit("biaxial_yade.py: the scene has no periodic cell")
        self.sigma0 = float(prm["sigma0"])
        self.rate = float(prm["shear_rate"])
        self.target = float(prm["shear_strain"])
        self.max_rate = float(prm["servo_max_rate"])
        if "shear_mu" in prm.get("_given", []):
            raise SystemExit("biaxial_yade.py: shear_mu is not mapped (give the law's mu instead)")
        self.correct_interval = int(correct_interval)
        self.finished = False
        self.errors = []
        self.ratios = []  # ptc.stressTensor[0,0] / getStress()[0,0] at each goal correction
        self.ly0 = None

    def engines(self):
        import __main__  # PyRunner commands run in the namespace of yade's __main__
        __main__._biaxial_yade_step = self.step
        self.ptc = PeriTriaxController(
            dynCell=False, stressMask=1, goal=Vector3(-self.sigma0, -(self.target + 1.0), 0.0),
            maxStrainRate=Vector3(self.max_rate, self.rate, 0.0), maxUnbalanced=-1.0, globUpdate=1,
            doneHook="", label="ptc")
        self.runner = PyRunner(command="_biaxial_yade_step()", iterPeriod=1, label="biaxial_yade")
        return [self.ptc, self.runner]

    def axial_strain(self):
        if self.ly0 is None:
            self.ly0 = O.cell.hSize[1, 1]
        return -math.log(O.cell.hSize[1, 1] / self.ly0)

    def step(self):
        # Runs after PeriTriaxController, before NewtonIntegrator, every step.
        if self.ly0 is None:
            self.ly0 = self.case.ref_size[1]
        if O.iter % self.correct_interval == 0:
            s = utils.getStress()
            measured = s[0, 0]
            own = self.ptc.stressTensor[0, 0]
            if measured < 0 and own < 0:
                self.ratios.append(own / measured)
            # Integral correction of the goal: removes the steady offset that the controller's
            # predicted stress leaves in the measured one (gain 0.5 per correction, stable since
            # the controller settles on a new goal within a few steps).
            g = self.ptc.goal[0] - 0.5 * (measured + self.sigma0)
            g = min(max(g, -1.2 * self.sigma0), -0.8 * self.sigma0)
            self.ptc.goal = Vector3(g, self.ptc.goal[1], 0.0)
            self.errors.append(abs(-measured / self.sigma0 - 1.0))
        if self.axial_strain() >= self.target:
            self.finished = True
            O.pause()

    def stage_name(self):
        return "shear"

    def done(self):
        return self.finished

    def stop_reason(self):
        return "biaxial_protocol: eps_a reached shear_strain"

    def summary(self):
        e = self.errors
        settled = [x for x in e[len(e) // 10:]] if e else []
        return {
            "boundary": "periodic", "sigma0_Pa": self.sigma0, "shear_rate_per_s": self.rate, "final_stage": "shear",
            "servo_max_rel_error_shear": max(e) if e else None,
            "servo_max_rel_error_shear_after_10pct_of_run": max(settled) if settled else None,
            "servo_mean_rel_error_shear": sum(e) / len(e) if e else None,
            "servo_rms_rel_error_shear": math.sqrt(sum(x * x for x in e) / len(e)) if e else None,
            "yade_controller": "PeriTriaxController(stressMask=1) steered on utils.getStress() every %d steps"
                               % self.correct_interval,
            "ptc_over_getstress_xx_min": min(self.ratios) if self.ratios else None,
            "ptc_over_getstress_xx_mean": sum(self.ratios) / len(self.ratios) if self.ratios else None,
            "ptc_over_getstress_xx_max": max(self.ratios) if self.ratios else None,
        }


def make_protocol(case, prm):
    if (prm.get("shear_path") or "monotonic") != "monotonic":
        from validation.yade.shear_paths import make_path  # the other shear paths
        return make_path(case, prm, PeriodicShear)
    return PeriodicShear(case, prm)
