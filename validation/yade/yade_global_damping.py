"""native global_damping (plugin/global_damping.cpp) in YADE, for validation/yade/run_case.py.

F = -alpha m v and T = -alpha I omega on each free DOF of each clump, v the velocity relative to the
cell's affine field (vel - velGrad pos: the native grain velocity is the fluctuation), taken at the
forces' step (the velocity of the last half step, as the leapfrog's). Mass and inertia are the
slab's (rho A t, rho J t), so the forces are t times the native N/m. A PyRunner between the
protocol engines and NewtonIntegrator applies it every step, the first included (initRun: a
PeriodicEngine skips step 0 by default), and books alpha (m v^2 + I omega^2) dt as the case's
viscous dissipation (J, slab). ctest yade_particle_dimer_global_damping checks it to 1e-4."""
from yade import O, PyRunner, Vector3


def global_damping_runner(case):
    alpha = case.global_alpha
    items = []
    for g, bid in enumerate(case.grain_body):
        st = O.bodies[bid].state
        bl = int(case.sc["grains"]["blocked"][g])
        items.append((bid, 0.0 if bl & 1 else alpha * st.mass, 0.0 if bl & 2 else alpha * st.mass,
                      0.0 if bl & 4 else alpha * st.inertia[2]))
    forces, bodies = O.forces, O.bodies

    def damp():
        L = O.cell.velGrad if O.periodic else None
        work = 0.0
        for bid, cmx, cmy, cit in items:
            st = bodies[bid].state
            v = st.vel - L * st.pos if L is not None else st.vel
            w = st.angVel[2]
            cx, cy, ct = cmx * v[0], cmy * v[1], cit * w
            forces.addF(bid, Vector3(-cx, -cy, 0.0))
            forces.addT(bid, Vector3(0.0, 0.0, -ct))
            work += cx * v[0] + cy * v[1] + ct * w
        case.viscous_dissipation += work * O.dt

    import __main__  # PyRunner commands run in the namespace of yade's __main__
    __main__._run_case_global_damping = damp
    return PyRunner(command="_run_case_global_damping()", iterPeriod=1, initRun=True, label="global_damping")
