#!/usr/bin/python3.11
"""The worked example of docs/python.md: a periodic biaxial test of 100 highly angular clumps, built
as a Python dict, stepped with a callback that records the curve, and plotted: sin(phi_mob) and the
volumetric strain against the axial strain, and the contact network at the end (force chains).
Writes biaxial_python.png and biaxial_python.toml (the same scene for `clump2d run`) in the working
directory. About half a minute on one core. ctest python_docs_example runs it as it is here.
"""
import clump2d
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sigma0 = 1e5  # Pa, the confining stress of the shear
scene = {
    "scene": {"name": "python-biaxial", "density": 2000.0, "steps": 5_000_000, "output_interval": 1000},
    "cell": {"periodic": True},
    # 100 grains of the high-angular series, 10-40 mm (the paper's grading), loose; stage 1 compacts them.
    "assembly": {"series": "high", "count": 100, "solid_fraction": 0.4, "seed": 1, "boundary": "periodic",
                 "gsd": [[10.0, 0.0], [20.0, 40.0], [30.0, 75.0], [40.0, 100.0]]},
    "engine": [
        {"type": "verlet_collider"},
        {"type": "linear_spring", "kn": 2.45e9, "ks": 2.45e9, "mu": 0.5},  # N/m per m of thickness
        {"type": "contact_dashpot", "zeta_n": 0.01, "zeta_t": 0.01},
        {"type": "biaxial_protocol", "boundary": "periodic",
         "compact_rate": 5.0, "compact_p": 0.5 * sigma0, "compact_mu": 0.0, "equilibrate_mu": 0.0,
         "equilibrate_unbalanced": 0.01, "allow_unjammed_equilibrium": True,
         "sigma0": sigma0, "shear_rate": 0.4, "shear_strain": 0.08},
        {"type": "global_damping", "alpha": 5.0},
        {"type": "leapfrog"},
        {"type": "critical_timestep", "safety": 0.5, "interval": 1000},
    ],
}
with open("biaxial_python.toml", "w") as f:
    f.write(clump2d.scene_toml(scene))  # `clump2d run biaxial_python.toml` runs the same scene

sim = clump2d.Simulation(scene)
curve = []  # (eps_a, eps_v, sin_phi) during shear, every 500 steps


def record(s):
    if s.stage == "shear":
        row = s.observe()
        curve.append((row["eps_a"], row["eps_v"], row["sin_phi"]))


sim.add_callback(record, every=500)
while not sim.stopped:  # the protocol stops the run at shear_strain
    sim.step(100_000)
    print("step %d, stage %s" % (sim.steps_done, sim.stage))

summary = sim.summary()
print("phi_max %.1f deg, solid fraction at shear start %.3f, valid %s"
      % (np.degrees(np.arcsin(max(c[2] for c in curve))), summary["solid_fraction_at_shear_start"], summary["valid"]))

eps_a, eps_v, sin_phi = np.array(curve).T
contacts = sim.contacts()
fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 4))
ax1.plot(100 * eps_a, sin_phi)
ax1.set(xlabel="axial strain (%)", ylabel="sin $\\phi_{mob}$", title="high, $\\sigma_3$ = %g kPa" % (sigma0 / 1e3))
ax2.plot(100 * eps_a, 100 * eps_v)
ax2.set(xlabel="axial strain (%)", ylabel="volumetric strain (%), dilation > 0")
# Force chains: each element pair in contact as a line, width by its normal force.
el = sim.elements
for k in range(len(el["x"])):
    ax3.add_patch(plt.Circle((el["x"][k], el["y"][k]), el["r"][k], color="0.85", lw=0))
pairs = contacts["wall"] < 0
fn = contacts["fn"][pairs]
for (a, b), f in zip(zip(contacts["from"][pairs], contacts["to"][pairs]), fn):
    ax3.plot([a[0], b[0]], [a[1], b[1]], color="k", lw=0.3 + 3 * max(f, 0) / fn.max())
ax3.set_aspect("equal")
ax3.autoscale()
ax3.set(title="contact forces at %.0f %% axial strain" % (100 * eps_a[-1]), xlabel="x (m)", ylabel="y (m)")
fig.tight_layout()
fig.savefig("biaxial_python.png", dpi=150)
print("wrote biaxial_python.png")
