# Default configuration of the paper campaign (validation/campaign/Snakefile). Override on the
# command line: snakemake ... --config tiny=true results=/tmp/tiny clump2d=build-compare/bin/clump2d
results: runs/paper            # everything goes here (relative = to the repository root)
clump2d: build/bin/clump2d     # the binary (relative = to the repository root)
python: /usr/bin/python3.11    # Debian's interpreter, with python3-matplotlib
tiny: false                    # true: 40 grains, 2 % axial strain (CI); false: the paper's 1000 grains, 20 %
threads_per_run: 1             # OMP_NUM_THREADS of each clump2d run (runs are also run side by side)
