# Script-driven tests (CLI end to end). Included by CMakeLists.txt; every engineer appends here.

# The validation drivers are the package validation/ run as `python3 -m validation.<...>`: the
# repository on PYTHONPATH, wherever ctest runs them from (validation/README.md, Package).
set(CLUMP2D_VALIDATION_ENV "PYTHONPATH=${CMAKE_SOURCE_DIR}")

# Native-engine verification (tests/test_cli_engine.cpp has the detailed checks): the dry run
# prints the pipeline and a bad scene fails with exit code 2 naming the key.
add_test(NAME cli_dry_run_pipeline
         COMMAND $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/tests/clumps_box.toml --dry-run)
set_tests_properties(cli_dry_run_pipeline PROPERTIES LABELS cli
                     PASS_REGULAR_EXPRESSION "pipeline:.*1\\. verlet_collider.*2\\. linear_spring.*3\\. leapfrog")
# Exit 2 exactly (bad input) with the key named: any other non-zero code (a crash, 1, 3) fails.
add_test(NAME cli_unknown_engine_fails
         COMMAND sh -c "out=$(\"$0\" run \"$1\" --dry-run 2>&1); rc=$?; echo \"$out\"; echo \"exit code $rc\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q \"key 'engine.1..type'\""
                 $<TARGET_FILE:clump2d> ${CMAKE_SOURCE_DIR}/cases/tests/bad/unknown_engine.toml)
set_tests_properties(cli_unknown_engine_fails PROPERTIES LABELS cli TIMEOUT 60
                     REQUIRED_FILES ${CMAKE_SOURCE_DIR}/cases/tests/bad/unknown_engine.toml)

# YADE cross-check, particle level (validation/yade/compare_particles.py): native yade_cundall_strack
# and YADE 2023.02a trajectories (x, y, theta, v, omega every 5 steps) agree to 1e-4 relative.
# dimer_global_damping checks the global_damping mapping (a PyRunner; validation/README.md). Measured:
# ~1e-12 or better; the native linear_spring law differs from YADE by ~1e-3 in omega on the same
# cases, so the tolerance separates the law variants. Needs yade and the Python module.
find_program(CLUMP2D_YADE_EXECUTABLE yade)
if(TARGET clump2d_py AND CLUMP2D_YADE_EXECUTABLE)
  foreach(case two_disc_normal oblique_disc dimer_rebound dimer_damped dimer_global_damping hertz_oblique_disc
               hertz_dimer_rebound)
    add_test(NAME yade_particle_${case}
             COMMAND /usr/bin/python3.11 -m validation.yade.compare_particles --tol 1e-4
                     --out ${CMAKE_BINARY_DIR}/yade_particles ${CMAKE_SOURCE_DIR}/validation/yade/cases/${case}.toml)
    set_tests_properties(yade_particle_${case} PROPERTIES LABELS yade TIMEOUT 300
                         ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
  endforeach()
endif()

# LIGGGHTS cross-check, assembly level, setup (a) (validation/liggghts/assembly_check.py): ~150
# clumped grains prepared natively; from that state one LIGGGHTS 2-D fix rigid shear to 10 % and
# 5 native replicas differing only in round-off (dt moved by 0..4 ulps). LIGGGHTS is judged against
# the native mean (clump2d compare --ensembles, validation/tolerances/assembly_ensemble.toml): the
# issue's bounds on sin(phi) peak / RMS and eps_v, each widened by 2 native sd, on eps_a up to where
# LIGGGHTS' servo loses the lateral stress (that must be past the native peak + 1 %). A native
# mu = 0.3 run must fail the same comparison (negative control). Two runs at a time (--jobs 2), so
# the test reserves 2 processors. Measured on the state of c1806a7, LIGGGHTS reading the Love
# stress: native sd of the peak 0.0007 (replicas separate from 3.4 %, the peak is at 4.0 %),
# LIGGGHTS - mean -0.0004 (limit 0.021), servo error mean 0.5 %, window 10 %; mu = 0.3 - mean
# -0.116; numbers in validation/README.md (LIGGGHTS, assembly level). ~4-5 min on 2 loaded cores.
if(EXISTS /usr/bin/liggghts AND TARGET clump2d_py)
  add_test(NAME liggghts_assembly_biaxial
           COMMAND /usr/bin/python3.11 -m validation.liggghts.assembly_check
                   --clump2d $<TARGET_FILE:clump2d> --work ${CMAKE_BINARY_DIR}/liggghts_assembly --jobs 2)
  set_tests_properties(liggghts_assembly_biaxial PROPERTIES LABELS liggghts TIMEOUT 900 PROCESSORS 2
                       ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
endif()

# Biaxial protocol: the default case parses and lists the protocol; its help prints the keys.
add_test(NAME biaxial_default_dry_run
         COMMAND $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/biaxial/default.toml --dry-run)
set_tests_properties(biaxial_default_dry_run PROPERTIES LABELS biaxial
                     PASS_REGULAR_EXPRESSION "biaxial_protocol\\(boundary=\"periodic\"")
# The main job (scripts/main.sh): the default case runs its four stages to the end of the shear and
# is a valid result (an exit 4 stops main.sh). ~15 s on one core.
add_test(NAME biaxial_default_main_job
         COMMAND bash -c "$<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/biaxial/default.toml --out ${CMAKE_BINARY_DIR}/main_job_default --quiet && grep -q '\"valid\": true' ${CMAKE_BINARY_DIR}/main_job_default/summary.json && grep -q '\"phi_max_deg\"' ${CMAKE_BINARY_DIR}/main_job_default/summary.json")
set_tests_properties(biaxial_default_main_job PROPERTIES LABELS biaxial TIMEOUT 300)
add_test(NAME biaxial_help COMMAND $<TARGET_FILE:clump2d> help biaxial_protocol)
set_tests_properties(biaxial_help PROPERTIES LABELS biaxial PASS_REGULAR_EXPRESSION "servo_gain.*shear_rate|shear_rate.*servo_gain")

# YADE cross-check, assembly level (validation/yade/compare_assembly.py): 150 clumps consolidated
# once natively; from that state one YADE shear to 10 % axial strain and 5 native replicas that
# differ only in round-off ([scene] dt moved by 0..4 ulps; each must report its dt, and they must
# not be identical). YADE is judged against the native mean (clump2d compare --ensembles,
# validation/tolerances/assembly_ensemble.toml): |delta sin(phi)_peak| <= 0.02, RMS delta sin(phi)
# <= 0.03, |delta eps_v(10 %)| <= 0.005, each widened by 2 native sd; lateral stress within 1 % of
# sigma0 in every run; YADE's dt the native one. A native mu = 0.2 run must fail the same
# comparison (negative control). Measured on the state of c1806a7: replicas separate from 1.9 %,
# native sd of the peak 0.0076, YADE - mean -0.006 (limit 0.035), mu = 0.2 fails on RMS and eps_v;
# numbers in validation/README.md (YADE, assembly level). ~0.5-1.5 min.
if(TARGET clump2d_py AND CLUMP2D_YADE_EXECUTABLE)
  add_test(NAME yade_assembly_shear
           COMMAND /usr/bin/python3.11 -m validation.yade.compare_assembly
                   --clump2d $<TARGET_FILE:clump2d> --out ${CMAKE_BINARY_DIR}/yade_assembly)
  set_tests_properties(yade_assembly_shear PROPERTIES LABELS yade TIMEOUT 400
                       ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
endif()

# What the cross-engine routes refuse and the split they offer (validation/route_checks.py, issue
# 16 part 6), on a 40-clump four-stage scene of each engine: the scene is refused with the reason
# and the split command (exit 2); --split runs the native four stages and the engine's shear from
# the consolidated state, with the native dt bit for bit; LIGGGHTS refuses a state with loaded
# tangential springs (--approximate drops them, listed in mapping_notes) and exports the dt of
# `run --from`; the round-off ensemble refuses replicas that cannot have measured scatter. ~10-20 s.
if(TARGET clump2d_py AND CLUMP2D_YADE_EXECUTABLE)
  add_test(NAME yade_route_checks
           COMMAND /usr/bin/python3.11 -m validation.route_checks --engine yade
                   --clump2d $<TARGET_FILE:clump2d> --work ${CMAKE_BINARY_DIR}/yade_route_checks)
  set_tests_properties(yade_route_checks PROPERTIES LABELS yade TIMEOUT 300
                       ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
endif()
# The speed harness (validation/speed/side_by_side.py) end to end on a small prepared state: the
# native timed partial shear (exit 4, "still running", accepted as a timing only), YADE -j1 and
# LIGGGHTS step the same state; every engine must be timed. Figures are printed, not asserted. ~1 min.
if(TARGET clump2d_py AND CLUMP2D_YADE_EXECUTABLE AND EXISTS /usr/bin/liggghts)
  add_test(NAME yade_side_by_side_smoke
           COMMAND /usr/bin/python3.11 -m validation.speed.side_by_side
                   --clump2d $<TARGET_FILE:clump2d> --grains 60 --steps 200 --expect native,yade,liggghts
                   --cache ${CMAKE_BINARY_DIR}/side_by_side/cache --work ${CMAKE_BINARY_DIR}/side_by_side/work
                   --out ${CMAKE_BINARY_DIR}/side_by_side/figures.json)
  set_tests_properties(yade_side_by_side_smoke PROPERTIES LABELS "yade;liggghts" TIMEOUT 600
                       ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
endif()
if(EXISTS /usr/bin/liggghts AND TARGET clump2d_py)
  add_test(NAME liggghts_route_checks
           COMMAND /usr/bin/python3.11 -m validation.route_checks --engine liggghts
                   --clump2d $<TARGET_FILE:clump2d> --work ${CMAKE_BINARY_DIR}/liggghts_route_checks)
  set_tests_properties(liggghts_route_checks PROPERTIES LABELS liggghts TIMEOUT 300 ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
endif()

# The paper campaign (validation/campaign) end to end in its tiny configuration: 40 grains, 2 %
# strain, 25 runs through Snakemake (assemblies, preps, runs, comparisons, report), then
# resumability (nothing redone; one deleted run is the only run redone), the Slurm profile's dry
# run, and cases/paper in step with make_cases.py. About 2 minutes on 2 cores.
find_program(CLUMP2D_SNAKEMAKE snakemake)
if(CLUMP2D_SNAKEMAKE AND EXISTS /usr/bin/python3.11)
  add_test(NAME cli_campaign_tiny
           COMMAND bash ${CMAKE_SOURCE_DIR}/validation/campaign/ci_tiny.sh $<TARGET_FILE:clump2d>
                   ${CMAKE_BINARY_DIR}/campaign_tiny)
  set_tests_properties(cli_campaign_tiny PROPERTIES LABELS cli TIMEOUT 400 RUN_SERIAL TRUE)
endif()

# LIGGGHTS cross-check, setup (b) (validation/liggghts/wallbox_check.py): 60 clumps in a wall box,
# native walls boundary vs LIGGGHTS quasi-2-D fix multisphere with mesh walls from the same state;
# asserts that it runs and holds the wall stress, records the differences. About 2 min.
if(EXISTS /usr/bin/liggghts AND TARGET clump2d_py)
  add_test(NAME liggghts_wallbox_multisphere
           COMMAND /usr/bin/python3.11 -m validation.liggghts.wallbox_check
                   --clump2d $<TARGET_FILE:clump2d> --work ${CMAKE_BINARY_DIR}/liggghts_wallbox)
  set_tests_properties(liggghts_wallbox_multisphere PROPERTIES LABELS liggghts TIMEOUT 400
                       ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}")
endif()

# Fuzz smoke test (fuzz/fuzz_scene_reader.cpp), only in a clang build configured with
# -DCLUMP2D_FUZZ=ON: 30 s of libFuzzer on the scene and outline readers from the seed corpus
# (fuzz/corpus: the cases/tests scenes and a few outlines). New inputs go to the build directory,
# never into the source tree. A crash, sanitizer report, leak or non-InputError exception fails it.
if(TARGET fuzz_scene_reader)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz_corpus)
  add_test(NAME fuzz_scene_reader_smoke
           COMMAND $<TARGET_FILE:fuzz_scene_reader> -max_total_time=30 -timeout=10 -rss_limit_mb=2048
                   ${CMAKE_BINARY_DIR}/fuzz_corpus ${CMAKE_SOURCE_DIR}/fuzz/corpus)
  set_tests_properties(fuzz_scene_reader_smoke PROPERTIES LABELS fuzz TIMEOUT 120)
endif()

# Circular specimen (cases/biaxial/circular.toml): the scene parses with the circular boundary,
# and a short run (a few thousand steps of compaction) writes its series with the specimen columns.
add_test(NAME biaxial_circular_dry_run
         COMMAND $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/biaxial/circular.toml --dry-run)
set_tests_properties(biaxial_circular_dry_run PROPERTIES LABELS biaxial
                     PASS_REGULAR_EXPRESSION "biaxial_protocol\\(boundary=\"circular\"")
# (3000 steps end the run inside compaction: the protocol did not finish, so the run is marked
# invalid, exit 4, with every output written.)
add_test(NAME biaxial_circular_short_run
         COMMAND bash -c "sed 's/^steps = .*/steps = 3000/' ${CMAKE_SOURCE_DIR}/cases/biaxial/circular.toml > ${CMAKE_BINARY_DIR}/circular_short.toml && ($<TARGET_FILE:clump2d> run ${CMAKE_BINARY_DIR}/circular_short.toml --out ${CMAKE_BINARY_DIR}/circular_short; test $? -eq 4) && grep -q 'circular_layer_grains' ${CMAKE_BINARY_DIR}/circular_short/summary.json && grep -q '\"valid\": false' ${CMAKE_BINARY_DIR}/circular_short/summary.json && test $(wc -l < ${CMAKE_BINARY_DIR}/circular_short/series.csv) -ge 6")
set_tests_properties(biaxial_circular_short_run PROPERTIES LABELS biaxial TIMEOUT 120)

# Mixtures (cases/biaxial/mixture.toml: [[assembly.shape]] entries, an own outline, a library
# outline given as a file and discs, by mass): the case parses and lists its grains; a short run
# writes the mixture's assembly (v2: series=mixture, a "# shape" line per entry, the types file's
# added columns) and a scene loading that file (`[assembly] file =`) runs to byte-identical series
# and assembly files (tests/mixture_run_check.sh). ~10 s.
add_test(NAME shapes_mixture_dry_run
         COMMAND $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/biaxial/mixture.toml --dry-run)
set_tests_properties(shapes_mixture_dry_run PROPERTIES LABELS shapes
                     PASS_REGULAR_EXPRESSION "160 grains.*biaxial_protocol\\(boundary=\"periodic\"")
add_test(NAME shapes_mixture_short_run
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/mixture_run_check.sh $<TARGET_FILE:clump2d> ${CMAKE_BINARY_DIR}/mixture_short)
set_tests_properties(shapes_mixture_short_run PROPERTIES LABELS shapes TIMEOUT 180 PASS_REGULAR_EXPRESSION "PASS:")

# The decomposition budget (shapes/decompose_cost.hpp) admits the campaign's own clumps: the high
# series' corners decomposition of the library (fidelity 0.02, min radius 0.015; the most costly
# of the three) for the paper's 1000-grain assembly. An assembly budget of 4e9 evaluations refused
# it (exit 2, "above the budget"), which stopped the campaign and the shape study. ~10 s.
add_test(NAME shapes_campaign_assembly_within_budget
         COMMAND $<TARGET_FILE:clump2d> shapes assembly ${CMAKE_SOURCE_DIR}/cases/paper/assembly_high.toml
                 --out ${CMAKE_BINARY_DIR}/campaign_assembly_budget/high.csv)
set_tests_properties(shapes_campaign_assembly_within_budget PROPERTIES LABELS shapes TIMEOUT 300)

# Benchmarks as smoke tests (label cli, so the default ctest run has them): `clump2d bench speed` on
# a 100-grain prepared assembly (prepared once into the build tree, ~10 s; then tiled 2 x 2) and the
# Google Benchmark kernels briefly on the same kind of state. They print their figures; nothing
# about time is asserted, only that they run and print numbers.
add_test(NAME cli_bench_speed_smoke
         COMMAND $<TARGET_FILE:clump2d> bench speed --series high --grains 100 --tiles 1,2 --threads 1 --steps 200
                 --warmup 20 --min-steps 20 --cache ${CMAKE_BINARY_DIR}/bench_smoke/speed
                 --out ${CMAKE_BINARY_DIR}/bench_smoke/speed.csv)
set_tests_properties(cli_bench_speed_smoke PROPERTIES LABELS cli TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "high +spatial +2 +400 +[0-9]+ +[0-9]+ +[0-9]+ +[0-9.e+-]+ +1 +[0-9]+ +[0-9]+ +[0-9]+")
# The campaign's corner-keeping clumps (--decomposition corners, min radius 0.015 d_eq by default):
# the header names the decomposition and a round row is printed (~15 circles a grain).
add_test(NAME cli_bench_speed_corners_smoke
         COMMAND $<TARGET_FILE:clump2d> bench speed --series round --grains 40 --decomposition corners --tiles 1
                 --threads 1 --steps 50 --warmup 10 --min-steps 10 --cache ${CMAKE_BINARY_DIR}/bench_smoke/corners)
set_tests_properties(cli_bench_speed_corners_smoke PROPERTIES LABELS cli TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "corners decomposition, fidelity 0.02, min radius 0.015 d_eq.*round +spatial +1 +40 +[0-9]+")
# (The bench targets are defined after this file is included: test for what creates them.)
find_package(benchmark QUIET)
if(CLUMP2D_BUILD_BENCH AND benchmark_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/bench/bench_kernels.cpp)
  add_test(NAME cli_bench_kernels_smoke
           COMMAND $<TARGET_FILE:bench_kernels> --benchmark_min_time=0.01)
  set_tests_properties(cli_bench_kernels_smoke PROPERTIES LABELS cli TIMEOUT 120
                       ENVIRONMENT "CLUMP2D_BENCH_GRAINS=100;CLUMP2D_BENCH_CACHE=${CMAKE_BINARY_DIR}/bench_smoke/kernels"
                       PASS_REGULAR_EXPRESSION "BM_ContactLaw +[0-9.]+ us")
endif()

# `clump2d report` (issue 7) on a directory that is not a campaign's: exit 2 and one line naming the
# path (the report itself is checked end to end by cli_campaign_tiny).
add_test(NAME cli_report_bad_dir
         COMMAND bash -c "out=$($<TARGET_FILE:clump2d> report ${CMAKE_BINARY_DIR}/no-such-campaign 2>&1); code=$?; echo \"$out\"; [ $code -eq 2 ] && echo \"$out\" | grep -q 'no-such-campaign: not a directory'")
set_tests_properties(cli_report_bad_dir PROPERTIES LABELS cli)

# Determinism for 1 vs 2 threads through the CLI (issue 9): the same scene run with --threads 1 and
# --threads 2 writes byte-identical series.csv, summary.json and state snapshots (timing.json, the
# only file that may differ, holds the wall time and the thread count). The scene's step cap ends
# it inside the protocol, so the run is marked invalid (exit 4) with every output written.
add_test(NAME cli_threads_byte_identical
         COMMAND bash -c "set -e; d=${CMAKE_BINARY_DIR}/threads_determinism; rm -rf $d; for t in 1 2; do OMP_WAIT_POLICY=PASSIVE CLUMP2D_MIN_PARALLEL_ITEMS=2048 $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/tests/threads_determinism.toml --out $d/t$t --threads $t --quiet || test $? -eq 4; done; n=0; for f in series.csv summary.json $(cd $d/t1 && ls *.state *.vtp); do cmp $d/t1/$f $d/t2/$f; n=$((n+1)); done; grep -q '\"threads\": 2' $d/t2/timing.json; echo \"byte-identical: $n files\"")
set_tests_properties(cli_threads_byte_identical PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "byte-identical: [3-9] files")

# The 400-grain fidelity ensemble (validation/accuracy/fidelity_ensemble.py, docs/accuracy.md) as a
# smoke test on 100 grains (fewer and the compacted cell is narrower than 3 collider cells), one seed, one coarse rung, 0.5 % of shear: assemblies, runs of two series
# and the table. Asserts that the table has both rows, nothing about the values.
add_test(NAME accuracy_fidelity_ensemble_smoke
         COMMAND bash -c "rm -rf ${CMAKE_BINARY_DIR}/fidelity_smoke && /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/validation/accuracy/fidelity_ensemble.py --clump2d $<TARGET_FILE:clump2d> --work ${CMAKE_BINARY_DIR}/fidelity_smoke --grains 100 --strain 0.005 --fidelities 0.05 --seeds 1 --series high,round --jobs 2")
set_tests_properties(accuracy_fidelity_ensemble_smoke PROPERTIES LABELS cli TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "\\| high \\| 0.05 \\|.*\\| round \\| 0.05 \\|")

# The Python API (issue 18, part 2; docs/python.md): scenes from a path, a TOML string or a dict,
# step(n) equal to `clump2d run` byte for byte, callbacks, numpy views, forces, InputError's parts
# (tests/python/test_python_api.py), and the worked example of docs/python.md as it is written.
if(TARGET clump2d_py)
  # The module's own tests import it from the build's module directory, given on PYTHONPATH.
  set(CLUMP2D_MODULE_PATH_ENV "PYTHONPATH=$<TARGET_FILE_DIR:clump2d_py>")
  add_test(NAME python_api
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_python_api.py
                   $<TARGET_FILE_DIR:clump2d_py> $<TARGET_FILE:clump2d> ${CMAKE_BINARY_DIR}/python_api)
  set_tests_properties(python_api PROPERTIES LABELS cli TIMEOUT 300 ENVIRONMENT "CLUMP2D_DATA_DIR=${CMAKE_SOURCE_DIR};${CLUMP2D_PYTHON_ENV};${CLUMP2D_MODULE_PATH_ENV}"
                       PASS_REGULAR_EXPRESSION "python_api: ok")
  add_test(NAME python_docs_example
           COMMAND bash -c "cd ${CMAKE_BINARY_DIR} && rm -rf python_example && mkdir python_example && cd python_example && PYTHONPATH=$<TARGET_FILE_DIR:clump2d_py> /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/docs/examples/python_biaxial.py && test -s biaxial_python.png && echo python_docs_example: ok")
  set_tests_properties(python_docs_example PROPERTIES LABELS cli TIMEOUT 300 ENVIRONMENT "CLUMP2D_DATA_DIR=${CMAKE_SOURCE_DIR};${CLUMP2D_PYTHON_ENV}"
                       PASS_REGULAR_EXPRESSION "python_docs_example: ok")
endif()

# pip install --no-build-isolation . into a virtual environment, used outside the source tree
# (tests/check_pip_install.sh).
if(TARGET clump2d_py)
  add_test(NAME python_pip_install
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/check_pip_install.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                   ${CMAKE_BINARY_DIR}/python_pip_install)
  set_tests_properties(python_pip_install PROPERTIES LABELS install TIMEOUT 600 PASS_REGULAR_EXPRESSION "python_pip_install: ok")
endif()

# The Python module raises where the CLI exits non-zero (issue 16, part 5): clump2d.run() on a
# scene that blows up raises clump2d.NumericalError, a bad scene clump2d.InputError.
if(TARGET clump2d_py)
  add_test(NAME python_module_guards
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_module_guards.py
                   $<TARGET_FILE_DIR:clump2d_py> ${CMAKE_BINARY_DIR}/python_module_guards)
  set_tests_properties(python_module_guards PROPERTIES LABELS stability ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_MODULE_PATH_ENV}"
                       PASS_REGULAR_EXPRESSION "python_module_guards: ok")
  # The module's hostile corpus (issue 30; tests/python/test_python_hostile.py, one interpreter per
  # row so that a crash is that row's failure): cyclic and 1e5-deep dicts and lists, integers past
  # int64, a second thread calling in while step() runs, a failed Simulation, velocity writes
  # booked as user work, step counts past the 64-bit counter. ~5 s.
  add_test(NAME python_hostile
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_python_hostile.py
                   $<TARGET_FILE_DIR:clump2d_py> ${CMAKE_BINARY_DIR}/python_hostile)
  set_tests_properties(python_hostile PROPERTIES LABELS stability TIMEOUT 300 ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_MODULE_PATH_ENV}"
                       PASS_REGULAR_EXPRESSION "python_hostile: ok")
  # Simulation.save_state(path) replaces only a regular file: device nodes, pipes and links made in
  # a temporary directory are refused with InputError and left as they were.
  add_test(NAME python_save_state_targets
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_save_state_targets.py $<TARGET_FILE_DIR:clump2d_py>)
  set_tests_properties(python_save_state_targets PROPERTIES LABELS cli TIMEOUT 60 ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_MODULE_PATH_ENV}" PASS_REGULAR_EXPRESSION "save_state_targets: ok")
  # The result schema the YADE and LIGGGHTS drivers take from the module (run/result_schema.cpp):
  # columns, units and shear metrics equal to the native runner's (tests/python/test_result_schema.py).
  add_test(NAME python_result_schema
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_result_schema.py
                   $<TARGET_FILE_DIR:clump2d_py> ${CMAKE_BINARY_DIR}/python_result_schema)
  set_tests_properties(python_result_schema PROPERTIES LABELS cli TIMEOUT 300
                       ENVIRONMENT "CLUMP2D_DATA_DIR=${CMAKE_SOURCE_DIR};${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}"
                       PASS_REGULAR_EXPRESSION "python_result_schema: ok")
  # Every per-grain field of the table (core/grain_fields.hpp) in the Python views, the scene dict,
  # the grains .vtp and `clump2d export` (tests/python/test_grain_fields.py). ~1 s.
  add_test(NAME python_grain_fields
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_grain_fields.py
                   $<TARGET_FILE_DIR:clump2d_py> $<TARGET_FILE:clump2d> ${CMAKE_BINARY_DIR}/python_grain_fields)
  set_tests_properties(python_grain_fields PROPERTIES LABELS cli TIMEOUT 120
                       ENVIRONMENT "CLUMP2D_DATA_DIR=${CMAKE_SOURCE_DIR};${CLUMP2D_PYTHON_ENV};${CLUMP2D_MODULE_PATH_ENV}"
                       PASS_REGULAR_EXPRESSION "python_grain_fields: ok")
  # The row formulas of the drivers (validation/formulas.py) against the native rows, double for
  # double through the module's observe() and within print precision from a native series.csv
  # (tests/python/test_validation_formulas.py). ~2 s.
  add_test(NAME validation_formulas
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_validation_formulas.py
                   $<TARGET_FILE:clump2d> ${CMAKE_BINARY_DIR}/validation_formulas)
  set_tests_properties(validation_formulas PROPERTIES LABELS "unit;validation" TIMEOUT 120
                       ENVIRONMENT "CLUMP2D_DATA_DIR=${CMAKE_SOURCE_DIR};${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}"
                       PASS_REGULAR_EXPRESSION "validation_formulas: ok")
endif()

# Python control between steps (issue 33 item 2; docs/python.md, Control): walls, grains and
# engine parameters set between steps, grains inserted and deleted, VTK frames, edits booked as
# user work (tests/python/test_python_control.py, ~2 s), and the worked example of docs/python.md
# (docs/examples/python_control.py, ~1 s) as it is written.
if(TARGET clump2d_py)
  add_test(NAME python_control
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_python_control.py
                   $<TARGET_FILE_DIR:clump2d_py> ${CMAKE_BINARY_DIR}/python_control)
  set_tests_properties(python_control PROPERTIES LABELS cli TIMEOUT 120 ENVIRONMENT "${CLUMP2D_PYTHON_ENV}"
                       PASS_REGULAR_EXPRESSION "python_control: ok")
  add_test(NAME python_control_example
           COMMAND bash -c "rm -rf ${CMAKE_BINARY_DIR}/python_control_example && PYTHONPATH=$<TARGET_FILE_DIR:clump2d_py> /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/docs/examples/python_control.py ${CMAKE_BINARY_DIR}/python_control_example")
  set_tests_properties(python_control_example PROPERTIES LABELS cli TIMEOUT 120 ENVIRONMENT "${CLUMP2D_PYTHON_ENV}"
                       PASS_REGULAR_EXPRESSION "python_control_example: ok")
endif()

# The progress display (issue 18, part 4): stage changes with their reasons, and the stage's
# progress toward its target instead of the step cap (tests/check_progress.sh).
add_test(NAME cli_progress
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/check_progress.sh $<TARGET_FILE:clump2d> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/cli_progress)
set_tests_properties(cli_progress PROPERTIES LABELS cli TIMEOUT 300 PASS_REGULAR_EXPRESSION "cli_progress: ok")

# The compare command the cross-engine split prints runs as printed (validation/split_route.py,
# issue 30): with --allow-invalid exactly when a run of the pair is marked invalid
# (tests/python/test_split_route.py, synthetic runs, no engine needed).
add_test(NAME split_route_command
         COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_split_route.py $<TARGET_FILE:clump2d>
                 ${CMAKE_BINARY_DIR}/split_route_command)
set_tests_properties(split_route_command PROPERTIES LABELS cli TIMEOUT 120 PASS_REGULAR_EXPRESSION "split_route_command: ok"
                     ENVIRONMENT "${CLUMP2D_VALIDATION_ENV}")

# The VTK output (issue 18, part 1), read back with VTK's own reader (Debian python3-vtk9, which
# scripts/setup.sh installs): collections, arrays, counts, contact geometry and forces, the force
# balance of each grain, unwrapped displacements (tests/python/test_vtk_output.py).
add_test(NAME vtk_output
         COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_vtk_output.py $<TARGET_FILE:clump2d>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/vtk_output)
set_tests_properties(vtk_output PROPERTIES LABELS cli TIMEOUT 300 PASS_REGULAR_EXPRESSION "vtk_output: ok")

# `clump2d --version` (issue 18, part 5): the version and the commit the build was configured from
# (CMakeLists.txt, CLUMP2D_GIT_COMMIT; "unknown" outside git), and the data directory it reads.
add_test(NAME cli_version COMMAND $<TARGET_FILE:clump2d> --version)
set_tests_properties(cli_version PROPERTIES LABELS cli
                     PASS_REGULAR_EXPRESSION "^clump2d ${PROJECT_VERSION} \\(commit ([0-9a-f]+(-dirty)?|unknown)\\)\ndata: /")

# `cmake --install` (issue 18, part 5; tests/install_check.sh): install into a temporary prefix,
# no source or build path in any installed file (strings), move the prefix, hide the source and
# build trees (mount namespace; else copy, build, install and delete a copy of the sources), then
# the installed binary (--version, help, a bundled case, plot, compare) and the installed Python
# module. ~5-10 s with a mount namespace; without one (or CLUMP2D_INSTALL_CHECK_MODE=copy) the copy is
# built: ~4 min at -j1 on 2 shared cores.
if(TARGET clump2d_py)
  add_test(NAME install_relocatable
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install_check.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(install_relocatable PROPERTIES LABELS install TIMEOUT 1800 PASS_REGULAR_EXPRESSION "install_check: PASS")
endif()

# The campaign through the Slurm profile on a real Slurm (issue 18, part 6;
# validation/campaign/ci_slurm.sh): a single-node Slurm from the Debian packages (munged,
# slurmctld, slurmd) started in a temporary directory, the tiny campaign through
# --profile validation/campaign/slurm, the report checked as cli_campaign_tiny checks it, every job
# a completed Slurm job; the daemons are stopped on every exit. Where Slurm cannot start (not
# root, packages missing, a daemon refusing) the script exits 77: ctest reports it as skipped,
# with the reason in its output. Uses both cores: run alone.
if(CLUMP2D_SNAKEMAKE AND EXISTS /usr/bin/python3.11)
  add_test(NAME campaign_slurm
           COMMAND bash ${CMAKE_SOURCE_DIR}/validation/campaign/ci_slurm.sh $<TARGET_FILE:clump2d>
                   ${CMAKE_BINARY_DIR}/campaign_slurm)
  set_tests_properties(campaign_slurm PROPERTIES LABELS slurm TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()

# Layers (issue 17; README.md, Layout): cmake/check_layers.py, which the build runs before any layer
# library, passes on the tree and fails on a planted wrong-direction include (a core file including
# protocols/, an effect including run/, the Python module including cli/, and across the diamond: an
# effect including shapes/, a protocol including plugin/ or shapes/, a shape including protocols/),
# naming file:line and both layers. ~1 s.
add_test(NAME check_layers
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/check_layers_test.py ${CMAKE_SOURCE_DIR})
set_tests_properties(check_layers PROPERTIES LABELS unit)

# The campaign report lists a run stopped by a numerical guard (failure.json) as FAILED and an
# invalid run as INVALID, with their reasons, marks both in its table and leaves both out of
# results.csv, instead of calling them missing or showing a value (validation/campaign/check_report_lists.py).
add_test(NAME campaign_report_lists
         COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/validation/campaign/check_report_lists.py
                 --work ${CMAKE_BINARY_DIR}/campaign_report_lists)
set_tests_properties(campaign_report_lists PROPERTIES LABELS cli TIMEOUT 300)

# The reference set (issue 31, item 1; tests/reference/README.md): 20 short runs over every engine,
# boundary and output (tests/reference/runs.toml), every output file compared bit for bit with
# its SHA-256 in tests/reference/manifest.json (timings and the version normalised); a difference
# is named by run, file, and the CSV row/column, JSON key or VTK array. The runs stay in
# build/reference_set for inspection. After a deliberate change:
#   python3 tests/reference/refset.py regenerate --clump2d build/bin/clump2d   (the reason goes in the commit)
# ~10 s on one core.
add_test(NAME reference_set
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/reference/refset.py check
                 --clump2d $<TARGET_FILE:clump2d> --work ${CMAKE_BINARY_DIR}/reference_set)
set_tests_properties(reference_set PROPERTIES LABELS unit TIMEOUT 120)
# The YADE mapping of biaxial_protocol's constant-volume and cyclic shear paths
# (validation/yade/shear_paths.py): the engine setup text of each path, and with yade both paths run
# through run_case.py from a native consolidated state (~10 s). Needs the Python module.
if(TARGET clump2d_py)
  add_test(NAME yade_shear_paths
           COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_yade_shear_paths.py
                   $<TARGET_FILE:clump2d> ${CMAKE_BINARY_DIR}/yade_shear_paths)
  set_tests_properties(yade_shear_paths PROPERTIES LABELS yade TIMEOUT 300
                       ENVIRONMENT "${CLUMP2D_PYTHON_ENV};${CLUMP2D_VALIDATION_ENV}"
                       PASS_REGULAR_EXPRESSION "test_yade_shear_paths: ok")
endif()

# Grains from images (issue 33 item 1; docs/image.md): `clump2d shapes from-image` on a synthetic
# image of known shapes (disc, square, ellipse, two touching discs that must be separated; areas and
# roundness within the tolerances stated in tests/python/test_from_image.py), its hostile rows
# (empty, all-white, cut grain, pixel sizes huge/zero/negative/NaN/inf, a non-image, a FIFO as the
# image, as --out and inside it, dangling links, the OpenCV module missing: exit 2, nothing written)
# and clump2d.shapes_from_image giving the CLI's rows. Needs python3-opencv and python3-skimage.
# ~6 s CPU.
add_test(NAME shapes_from_image
         COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_from_image.py $<TARGET_FILE:clump2d>
                 ${CMAKE_BINARY_DIR}/shapes_from_image $<$<TARGET_EXISTS:clump2d_py>:$<TARGET_FILE_DIR:clump2d_py>>)
set_tests_properties(shapes_from_image PROPERTIES LABELS shapes TIMEOUT 300
                     ENVIRONMENT "CLUMP2D_DATA_DIR=${CMAKE_SOURCE_DIR};${CLUMP2D_PYTHON_ENV}"
                     PASS_REGULAR_EXPRESSION "test_from_image: ok")
# The shipped image example (cases/image/sand.png, traced into cases/image/sand/) still traces to
# the shipped 40 outlines, and the biaxial scene built from them (cases/biaxial/from_image.toml)
# runs to a valid result (~5 s CPU).
add_test(NAME shapes_from_image_example
         COMMAND bash -c "set -e; rm -rf ${CMAKE_BINARY_DIR}/from_image_example; $<TARGET_FILE:clump2d> shapes from-image ${CMAKE_SOURCE_DIR}/cases/image/sand.png --pixel-size 0.05mm --out ${CMAKE_BINARY_DIR}/from_image_example/trace | grep -q '^40 grains measured'; for f in ${CMAKE_SOURCE_DIR}/cases/image/sand/grain_*.csv; do cmp $f ${CMAKE_BINARY_DIR}/from_image_example/trace/$(basename $f); done; cd ${CMAKE_SOURCE_DIR} && $<TARGET_FILE:clump2d> run cases/biaxial/from_image.toml --out ${CMAKE_BINARY_DIR}/from_image_example/run --quiet && grep -q '\"valid\": true' ${CMAKE_BINARY_DIR}/from_image_example/run/summary.json && echo from_image_example: ok")
set_tests_properties(shapes_from_image_example PROPERTIES LABELS shapes TIMEOUT 300 PASS_REGULAR_EXPRESSION "from_image_example: ok")
# `clump2d shapes measure FILE` takes outline files as arguments, as --outline (issue 33 item 6).
add_test(NAME cli_shapes_measure_positional
         COMMAND $<TARGET_FILE:clump2d> shapes measure ${CMAKE_SOURCE_DIR}/cases/outlines/flake.csv)
set_tests_properties(cli_shapes_measure_positional PROPERTIES LABELS shapes PASS_REGULAR_EXPRESSION "flake.csv,286.25,19.091")
# Examples that work as shipped (issue 33 item 6; tests/check_examples.py): every cases/*.toml that
# README.md or docs/*.md names runs to a valid result, or its first line says
# "# INVALID by design (exit 4): REASON" and the run does end invalid. default.toml and
# from_image.toml are run by their own ctests. ~40 s CPU, two runs at a time.
add_test(NAME cli_examples_as_shipped
         COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/check_examples.py $<TARGET_FILE:clump2d> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/examples_as_shipped)
set_tests_properties(cli_examples_as_shipped PROPERTIES LABELS cli TIMEOUT 900 PROCESSORS 2
                     PASS_REGULAR_EXPRESSION "check_examples: ok")

# ParaView, tested in ParaView (issue 33 item 3; tests/paraview/check_paraview.py, under pvpython and
# xvfb-run): a 40-grain periodic biaxial run with VTK frames; every .pvd loads with ParaView's reader
# with its arrays and times, the plain .vtp file series keeps the times (FieldData TimeValue), a
# frame renders to a non-empty PNG, and the shipped macro validation/paraview/clump2d_view.py builds
# and renders its pipeline (tubes coloured by fn, velocity arrows). Skipped (77) with its reason
# where ParaView cannot start. ~25 s (ParaView starts twice).
add_test(NAME paraview_pvd
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/paraview/paraview_check.sh $<TARGET_FILE:clump2d> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/paraview_pvd)
set_tests_properties(paraview_pvd PROPERTIES LABELS vtk TIMEOUT 300 SKIP_RETURN_CODE 77)

# `clump2d render` looked at pixel by pixel (issue 33 item 4; tests/python/test_render.py): a stack
# of discs and a dimer drawn where the frame's .vtp says in each grain's colour (by grain, by spin),
# white elsewhere, each contact line as wide as its force; a periodic biaxial run's frames (--all)
# and its MP4 (ffprobe: H.264, one frame per PNG) when ffmpeg is installed. ~15 s.
add_test(NAME cli_render
         COMMAND /usr/bin/python3.11 ${CMAKE_SOURCE_DIR}/tests/python/test_render.py $<TARGET_FILE:clump2d>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/cli_render)
set_tests_properties(cli_render PROPERTIES LABELS "cli;vtk" TIMEOUT 300 PASS_REGULAR_EXPRESSION "render: ok")

# A wrong contact kernel fails at ContactLaw<K> with the one requirement of the ContactKernel
# concept it misses (plugin/contact_kernel.hpp): tests/compile_fail/contact_law_bad_kernel.cpp
# (a kernel without slip_limit) must not compile, with that message. Without the concept the error
# would come from inside the class ("has no member named"), which this expression does not match.
add_test(NAME contact_law_bad_kernel_refused
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${CMAKE_SOURCE_DIR}/standalone -I${CMAKE_SOURCE_DIR}
                 -I${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/tests/compile_fail/contact_law_bad_kernel.cpp)
set_tests_properties(contact_law_bad_kernel_refused PROPERTIES LABELS unit TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "satisfaction of .+ContactKernel<Kernel>.+required expression .+k\\.slip_limit\\(step, 0\\.0, false\\).+ is invalid")
