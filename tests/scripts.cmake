# Script-driven tests (CLI end to end). Included by CMakeLists.txt; every engineer appends here.

# Native-engine verification (tests/test_cli_engine.cpp has the detailed checks): the dry run
# prints the pipeline and a bad scene fails with exit code 2 naming the key.
add_test(NAME cli_dry_run_pipeline
         COMMAND $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/tests/clumps_box.toml --dry-run)
set_tests_properties(cli_dry_run_pipeline PROPERTIES LABELS cli
                     PASS_REGULAR_EXPRESSION "pipeline:.*1\\. verlet_collider.*2\\. linear_spring.*3\\. leapfrog")
add_test(NAME cli_unknown_engine_fails
         COMMAND $<TARGET_FILE:clump2d> run ${CMAKE_SOURCE_DIR}/cases/tests/bad/unknown_engine.toml --dry-run)
set_tests_properties(cli_unknown_engine_fails PROPERTIES LABELS cli WILL_FAIL TRUE)
