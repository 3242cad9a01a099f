# The YADE side of biaxial_protocol's shear paths other than "monotonic" (standalone/protocols/
# constant_volume_shear.* and cyclic_shear.*), for run_case.py through biaxial_yade.make_protocol.
#
# Each path's engine setup is written as YADE Python text (setup_text) and that text is what the
# driver runs: the file `yade_shear_path.py` in the output directory is the exact setup of the run,
# and the test (tests/python/test_yade_shear_paths.py) reads the same text without YADE.
#
# constant_volume: no PeriTriaxController (its stressMask = 0 strain control moves each axis at a
#   rate of its own, so the area drifts by rate^2 dt^2 a step); a PyRunner before NewtonIntegrator
#   sets O.cell.velGrad = diag(lateral, -shear_rate) each step, with the native rule
#   lateral = -(1 - A0 / (A (1 - shear_rate dt))) / dt (YADE's extension-positive sign), which holds
#   det(hSize) at its value at the start of shear to round-off.
# cyclic: PeriTriaxController(stressMask = 1) as the monotonic shear (x stress-controlled at sigma0,
#   with biaxial_yade.py's goal correction), y strain-controlled at shear_rate toward a far goal whose
#   sign the PyRunner flips at +-cyclic_amplitude; it stops after cyclic_cycles cycles back at 0.
import math


def path_of(prm):
    return prm.get("shear_path") or "monotonic"


def setup_text(prm):
    """The YADE engine setup of the path as Python source: defines `engines`, a list to append to
    O.engines before NewtonIntegrator, and uses _shear_path_step (the driver's per-step hook)."""
    path = path_of(prm)
    sigma0, rate = float(prm["sigma0"]), float(prm["shear_rate"])
    if path == "constant_volume":
        return ("# biaxial_protocol shear_path = \"constant_volume\": strain-controlled cell, constant area\n"
                "cv_runner = PyRunner(command=\"_shear_path_step()\", iterPeriod=1, label=\"constant_volume\")\n"
                "engines = [cv_runner]\n"
                "# each step: O.cell.velGrad = Matrix3(lateral, 0, 0, 0, -%r, 0, 0, 0, 0), "
                "lateral = -(1 - A0 / (A (1 - %r O.dt))) / O.dt\n" % (rate, rate))
    if path == "cyclic":
        return ("# biaxial_protocol shear_path = \"cyclic\": cycles of +-%r in eps_a at constant lateral stress\n"
                "ptc = PeriTriaxController(dynCell=False, stressMask=1, goal=Vector3(%r, %r, 0.0),\n"
                "                          maxStrainRate=Vector3(%r, %r, 0.0), maxUnbalanced=-1.0, globUpdate=1,\n"
                "                          doneHook=\"\", label=\"ptc\")\n"
                "cyclic_runner = PyRunner(command=\"_shear_path_step()\", iterPeriod=1, label=\"cyclic\")\n"
                "engines = [ptc, cyclic_runner]\n"
                % (float(prm.get("cyclic_amplitude") or 0.01), -sigma0, -1.0, float(prm["servo_max_rate"]), rate))
    raise SystemExit("shear_paths.py: shear_path = \"%s\" has no YADE mapping (mapped: constant_volume, cyclic)" % path)


def _run_setup(case, prm, step):
    if getattr(case, "out", ""):  # the setup this run uses, for the record
        import os
        os.makedirs(case.out, exist_ok=True)
        with open(os.path.join(case.out, "yade_shear_path.py"), "w") as f:
            f.write(setup_text(prm))
    import __main__  # the namespace `yade -x` runs scripts in: O, PyRunner, PeriTriaxController, ...
    __main__._shear_path_step = step
    ns = dict(vars(__main__))
    exec(setup_text(prm), ns)  # noqa: S102 (the text is this module's own)
    return ns


def make_path(case, prm, periodic_shear):
    """The driver of prm's path (the interface of biaxial_yade.PeriodicShear); periodic_shear is that
    class, whose checks and lateral goal correction the cyclic path reuses."""
    path = path_of(prm)
    if path == "constant_volume":
        return ConstantVolume(case, prm)
    if path == "cyclic":
        return _cyclic_class(periodic_shear)(case, prm)
    setup_text(prm)  # refuses the path
    return None


class ConstantVolume:
    def __init__(self, case, prm):
        if prm.get("boundary") != "periodic" or prm.get("start_stage") != "shear":
            raise SystemExit("shear_paths.py: constant_volume is mapped for boundary = \"periodic\", start_stage = "
                             "\"shear\" only")
        self.case, self.prm = case, prm
        self.rate, self.target = float(prm["shear_rate"]), float(prm["shear_strain"])
        self.tolerance = float(prm.get("constant_volume_tolerance") or 1e-6)
        self.area0, self.max_dev, self.finished = None, 0.0, False
        self.ly0 = None

    def engines(self):
        ns = _run_setup(self.case, self.prm, self.step)
        return ns["engines"]

    def step(self):
        from __main__ import O, Matrix3
        h = O.cell.hSize
        area = abs(h[0, 0] * h[1, 1] - h[0, 1] * h[1, 0])
        if self.area0 is None:
            self.area0, self.ly0 = area, self.case.ref_size[1]
        self.max_dev = max(self.max_dev, abs(area / self.area0 - 1.0))
        dt = O.dt
        lateral = -(1.0 - self.area0 / (area * (1.0 - self.rate * dt))) / dt  # YADE: extension positive
        O.cell.velGrad = Matrix3(lateral, 0, 0, 0, -self.rate, 0, 0, 0, 0)
        if -math.log(h[1, 1] / self.ly0) >= self.target:
            self.finished = True
            O.pause()

    def stage_name(self):
        return "shear"

    def done(self):
        return self.finished

    def stop_reason(self):
        return "biaxial_protocol: eps_a reached shear_strain"

    def summary(self):
        return {"boundary": "periodic", "sigma0_Pa": float(self.prm["sigma0"]), "shear_rate_per_s": self.rate,
                "final_stage": "shear", "shear_path": "constant_volume",
                "constant_volume": {"area_m2": self.area0, "area_max_rel_deviation": self.max_dev,
                                    "area_tolerance": self.tolerance},
                "yade_controller": "O.cell.velGrad set by a PyRunner every step (constant det hSize)"}


def _cyclic_class(periodic_shear):
    class Cyclic(periodic_shear):
        def __init__(self, case, prm):
            periodic_shear.__init__(self, case, prm)
            self.prm = prm
            self.amplitude = float(prm.get("cyclic_amplitude") or 0.01)
            self.cycles = int(float(prm.get("cyclic_cycles") or 3))
            self.direction, self.reversals = 1, []
            self.target = float("inf")  # the monotonic path's end does not apply

        def engines(self):
            ns = _run_setup(self.case, self.prm, self.step)
            self.ptc = ns["ptc"]
            return ns["engines"]

        def step(self):
            from __main__ import O, Vector3
            periodic_shear.step(self)
            eps = self.axial_strain()
            if len(self.reversals) >= 2 * self.cycles and eps >= 0.0:
                self.reversals.append(eps)
                self.finished = True
                O.pause()
            elif len(self.reversals) < 2 * self.cycles and self.direction * eps >= self.amplitude:
                self.reversals.append(eps)
                self.direction = -self.direction
                # PeriTriaxController: a negative strain goal compresses; far, so the rate stays constant.
                self.ptc.goal = Vector3(self.ptc.goal[0], -self.direction * 1.0, 0.0)

        def stop_reason(self):
            return "biaxial_protocol: cyclic_cycles done"

        def summary(self):
            j = periodic_shear.summary(self)
            j.update({"shear_path": "cyclic", "cyclic": {"amplitude": self.amplitude, "cycles": self.cycles,
                                                         "reversals": [{"eps_a": e} for e in self.reversals]}})
            return j

    return Cyclic
