# Default configuration of the paper campaign (validation/campaign/Snakefile). Override on the
# command line: snakemake ... --config tiny=true results=/tmp/tiny clump2d=build-compare/bin/clump2d
results: runs/paper            # everything goes here (relative = to the repository root)
clump2d: build/bin/clump2d     # the binary (relative = to the repository root)
python: /usr/bin/python3.11    # Debian's interpreter, with python3-matplotlib
cases: cases/paper             # the committed scene files (they point at results runs/paper)
tiny: false                    # true: 40 grains, 2 % axial strain (CI); false: the paper's 1000 grains, 20 %
count: 0                       # > 0: grains per assembly (scene files generated into RESULTS/cases)
shear_strain: 0                # > 0: axial strain of the shear stage (generated scene files)
generate_cases: false          # true: generate the scene files into RESULTS/cases even at full size
threads_per_run: 1             # CLUMP2D_THREADS of each clump2d run (runs are also run side by side; results do not depend on it)
