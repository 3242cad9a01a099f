cmake_minimum_required(VERSION 3.22)
project(clump2d VERSION 0.1.0 LANGUAGES CXX)

# Release by default: DEM runs are useless in Debug and the tests run real simulations.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the Python module links the same library
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CLUMP2D_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CLUMP2D_BUILD_PYTHON "Build the Python module for YADE's interpreter" ON)
option(CLUMP2D_BUILD_BENCH "Build the Google Benchmark kernels" ON)

option(CLUMP2D_WERROR "Treat compiler warnings as errors (.ci/run turns it on)" OFF)

# -Wconversion: an implicit narrowing (size_t -> double, double -> int) is written out where it is
# meant; -Wshadow: no name hides another in scope. Third-party headers come in as system headers.
add_compile_options(-Wall -Wextra -Wshadow -Wconversion -Wpedantic)
if(CLUMP2D_WERROR)
  # GCC 12 at -O3 reports std::string's operator+ as an overlapping memcpy (-Wrestrict, GCC bug
  # 105329, a false positive inside libstdc++): it stays a warning.
  add_compile_options(-Werror -Wno-error=restrict)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # SHA-256 of the scene file (core/sha256.cpp)
find_package(pugixml 1.11 CONFIG REQUIRED)  # SVG outline files (shapes/outline_svg.cpp; Debian libpugixml-dev)

# The codebase in layers (issue 17; README.md, Layout), one static library each, linking only the
# layers below it (PUBLIC, so a user of one gets the lower ones too):
#   geometry < core < {shapes | effects (plugin/) | protocols} < run < bench_state (bench/prepared_state)
# The CLI, the tests and the Python module link them, so they all run the same code (the rule of
# the codebases in ../shared/STYLE.md). Sources are globbed so that adding an effect is one file
# pair plus one row in plugin/registry.cpp.
# Every layer compiles with the same flags, include roots, definitions and dependencies that the one
# library had (clump2d_flags), so the objects and the results are those of before the split.
add_library(clump2d_flags INTERFACE)
target_include_directories(clump2d_flags INTERFACE ${CMAKE_SOURCE_DIR}/standalone ${CMAKE_SOURCE_DIR})
target_link_libraries(clump2d_flags INTERFACE PkgConfig::TOMLPP nlohmann_json::nlohmann_json Eigen3::Eigen Boost::headers)
if(OpenMP_CXX_FOUND)
  target_link_libraries(clump2d_flags INTERFACE OpenMP::OpenMP_CXX)
endif()
target_compile_definitions(clump2d_flags INTERFACE CLUMP2D_VERSION="${PROJECT_VERSION}")

# A link does not notice an include in the wrong direction (an inline function needs no symbol), so
# the build checks the includes first: a file including a higher layer stops `make`, naming the
# file, the line and both layers (cmake/check_layers.py; ctest check_layers plants one).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_target(check_layers ALL
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/cmake/check_layers.py ${CMAKE_SOURCE_DIR}
  COMMENT "Checking that every include points to the same or a lower layer" VERBATIM)

set(CLUMP2D_LAYER_TARGETS "")  # every layer library, for fuzz/CMakeLists.txt's instrumentation
# clump2d_layer(TARGET [DIRS dir...] [SOURCES file...] [BELOW lower_target...]): a layer's library of
# the .cpp files in DIRS (globbed) and SOURCES, linking the layers directly below it (the diamond of
# cmake/check_layers.py's BELOW); it is built after the include check passes.
function(clump2d_layer target)
  cmake_parse_arguments(L "" "" "DIRS;SOURCES;BELOW" ${ARGN})
  set(sources ${L_SOURCES})
  foreach(dir ${L_DIRS})
    file(GLOB dir_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
    list(APPEND sources ${dir_sources})
  endforeach()
  add_library(${target} STATIC ${sources})
  target_link_libraries(${target} PUBLIC clump2d_flags ${L_BELOW})
  add_dependencies(${target} check_layers)
  set(CLUMP2D_LAYER_TARGETS ${CLUMP2D_LAYER_TARGETS} ${target} PARENT_SCOPE)
endfunction()
clump2d_layer(clump2d_geometry DIRS standalone/geometry)
clump2d_layer(clump2d_core DIRS standalone/core BELOW clump2d_geometry)
target_link_libraries(clump2d_core PRIVATE OpenSSL::Crypto)  # core/sha256.cpp only
clump2d_layer(clump2d_shapes DIRS standalone/shapes BELOW clump2d_core)
target_link_libraries(clump2d_shapes PRIVATE pugixml::pugixml)  # shapes/outline_svg.cpp only
# shapes, effects and protocols sit side by side on core; run is the first layer that uses them all.
clump2d_layer(clump2d_effects DIRS plugin BELOW clump2d_core)
clump2d_layer(clump2d_protocols DIRS standalone/protocols BELOW clump2d_core)
clump2d_layer(clump2d_run DIRS standalone/run BELOW clump2d_shapes clump2d_effects clump2d_protocols)
clump2d_layer(clump2d_bench_state SOURCES ${CMAKE_SOURCE_DIR}/bench/prepared_state.cpp BELOW clump2d_run)
# Everything, under the one name the tests, the CLI and fuzz/ link.
add_library(clump2d_lib INTERFACE)
target_link_libraries(clump2d_lib INTERFACE clump2d_bench_state)
# No source path is compiled into the libraries: an installed binary finds its data relative to
# itself (standalone/core/data_dir.cpp), a build-tree binary through this file, which is never
# installed. Tests and benchmarks (never installed) get CLUMP2D_SOURCE_DIR for their own cases.
file(WRITE ${CMAKE_BINARY_DIR}/clump2d-source-dir "${CMAKE_SOURCE_DIR}\n")

# The git commit of the source, known at configure time (`clump2d --version`, bench provenance).
# -DCLUMP2D_GIT_COMMIT=... sets it for a tree without .git (a release tarball).
if(NOT DEFINED CLUMP2D_GIT_COMMIT)
  set(CLUMP2D_GIT_COMMIT "unknown")
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${CMAKE_SOURCE_DIR} rev-parse --short=12 HEAD
                    OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
    if(_rc EQUAL 0 AND _commit)
      execute_process(COMMAND ${GIT_EXECUTABLE} -C ${CMAKE_SOURCE_DIR} status --porcelain --untracked-files=no
                      OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      set(CLUMP2D_GIT_COMMIT "${_commit}")
      if(_dirty)
        set(CLUMP2D_GIT_COMMIT "${_commit}-dirty")
      endif()
      # Configure again when HEAD moves (commit, checkout, reset all append to logs/HEAD), so that
      # the next build does not print a stale commit.
      execute_process(COMMAND ${GIT_EXECUTABLE} -C ${CMAKE_SOURCE_DIR} rev-parse --path-format=absolute --git-path logs/HEAD
                      OUTPUT_VARIABLE _head_log OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(_head_log AND EXISTS "${_head_log}")
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_head_log}")
      endif()
    endif()
  endif()
endif()
# A generated header (rewritten only when its text changes), included by the CLI files that print it.
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/clump2d_build_info.hpp
     CONTENT "// Generated by CMakeLists.txt at configure time.\n#pragma once\n#define CLUMP2D_GIT_COMMIT \"@CLUMP2D_GIT_COMMIT@\"\n")

file(GLOB CLUMP2D_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/standalone/cli/*.cpp)
add_executable(clump2d ${CLUMP2D_CLI_SOURCES})
target_link_libraries(clump2d PRIVATE clump2d_lib CLI11::CLI11)
target_include_directories(clump2d PRIVATE ${CMAKE_BINARY_DIR}/generated)

# libFuzzer targets for the scene and outline readers (fuzz/; clang++ only, instruments the library).
option(CLUMP2D_FUZZ "Build the libFuzzer targets in fuzz/ (needs -DCMAKE_CXX_COMPILER=clang++)" OFF)
if(CLUMP2D_FUZZ AND EXISTS ${CMAKE_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

if(CLUMP2D_BUILD_PYTHON AND EXISTS ${CMAKE_SOURCE_DIR}/python/python_module.cpp)
  # YADE runs on Debian's /usr/bin/python3.11, not on whatever python3 is first on PATH.
  set(Python_EXECUTABLE /usr/bin/python3.11 CACHE FILEPATH "Interpreter the module is built for")
  find_package(Python 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB CLUMP2D_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/*.cpp)
  pybind11_add_module(clump2d_py ${CLUMP2D_PYTHON_SOURCES})
  target_link_libraries(clump2d_py PRIVATE clump2d_run)  # python sits on run, beside the CLI
  set_target_properties(clump2d_py PROPERTIES OUTPUT_NAME clump2d LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
endif()

if(CLUMP2D_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One executable per tests/test_<thing>.cpp. Its label is declared here, not read off the file
  # name (test_yade_cundall_strack checks the native twin law and needs no YADE): a file is `unit`
  # unless a list below names it, so that a suite can be run alone (`ctest -L liggghts`,
  # `-L stability`, `-L biaxial`). The script tests (tests/scripts.cmake) set their own labels.
  file(GLOB CLUMP2D_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
  set(CLUMP2D_TEST_LABEL_liggghts test_liggghts_particles)  # runs LIGGGHTS (validation/liggghts/run_case.py)
  set(CLUMP2D_TEST_LABEL_stability test_stability_blowup test_stability_cases test_stability_guards)
  set(CLUMP2D_TEST_LABEL_biaxial test_biaxial_affine test_biaxial_checkpoint test_biaxial_circular
      test_biaxial_circular_servo test_biaxial_equal_volume test_biaxial_run test_biaxial_servo test_biaxial_stress
      test_biaxial_shear_paths test_biaxial_stress_servo test_biaxial_tiling test_biaxial_validity)
  set(CLUMP2D_TEST_LABEL_shapes test_shapes_campaign_descriptors test_shapes_decompose_cost test_shapes_library
      test_shapes_assembly_picture test_shapes_mixture test_shapes_svg_outline)
  set(CLUMP2D_TEST_LABEL_cli test_cli_bad_input test_cli_compare test_cli_compare_hostile test_cli_engine
      test_cli_from_first_row test_cli_hostile test_cli_hostile_outputs test_cli_hostile_state
      test_cli_hostile_render test_cli_output_integrity test_cli_plot test_cli_restart test_cli_resume)
  # Every GoogleTest case gets a TIMEOUT (seconds, each case on its own): the longest cases take
  # ~20 s on one core, so 300 s is a hung case, not a slow machine; the suites that start an
  # external engine or run to a blow-up get 900 s.
  set(CLUMP2D_TEST_TIMEOUT_DEFAULT 300)
  set(CLUMP2D_TEST_TIMEOUT_liggghts 900)
  set(CLUMP2D_TEST_TIMEOUT_stability 900)
  set(CLUMP2D_TEST_LABELS liggghts stability biaxial shapes cli)
  foreach(label ${CLUMP2D_TEST_LABELS})
    foreach(name ${CLUMP2D_TEST_LABEL_${label}})
      if(NOT EXISTS ${CMAKE_SOURCE_DIR}/tests/${name}.cpp)
        message(FATAL_ERROR "CLUMP2D_TEST_LABEL_${label} names tests/${name}.cpp, which does not exist")
      endif()
    endforeach()
  endforeach()
  # Every test that imports the Python module (the cross-engine drivers through
  # validation/clump2d_module.py, the Python tests) is told where this build put it, so that any
  # build directory works (one outside the source tree, or beside another build*/ whose module the
  # drivers' fallback search would pick). Script tests add ${CLUMP2D_PYTHON_ENV} to ENVIRONMENT;
  # the gtest executables get it as an ENVIRONMENT_MODIFICATION (gtest_discover_tests' PROPERTIES
  # is one flat list of names and values, so ENVIRONMENT cannot take a second entry there).
  set(CLUMP2D_PYTHON_ENV "")
  set(CLUMP2D_GTEST_PYTHON_ENV "")
  if(TARGET clump2d_py)
    set(CLUMP2D_PYTHON_ENV "CLUMP2D_PYTHON=$<TARGET_FILE_DIR:clump2d_py>")
    set(CLUMP2D_GTEST_PYTHON_ENV ENVIRONMENT_MODIFICATION "CLUMP2D_PYTHON=set:${CMAKE_BINARY_DIR}/python")
  endif()
  foreach(src ${CLUMP2D_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    set(label unit)
    foreach(l ${CLUMP2D_TEST_LABELS})
      if(name IN_LIST CLUMP2D_TEST_LABEL_${l})
        set(label ${l})
      endif()
    endforeach()
    set(timeout ${CLUMP2D_TEST_TIMEOUT_DEFAULT})
    if(DEFINED CLUMP2D_TEST_TIMEOUT_${label})
      set(timeout ${CLUMP2D_TEST_TIMEOUT_${label}})
    endif()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE clump2d_lib GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE CLUMP2D_BINARY_DIR="${CMAKE_BINARY_DIR}"
                                               CLUMP2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    # Passive OpenMP waiting: ctest runs tests side by side, and spinning threads of a threaded test
    # would starve the others (results do not depend on it, only the time).
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                         ENVIRONMENT OMP_WAIT_POLICY=PASSIVE ${CLUMP2D_GTEST_PYTHON_ENV}
                         DISCOVERY_TIMEOUT 60)
  endforeach()
  # Script-driven tests (CLI end to end, cross-engine drivers) register themselves here.
  if(EXISTS ${CMAKE_SOURCE_DIR}/tests/scripts.cmake)
    include(${CMAKE_SOURCE_DIR}/tests/scripts.cmake)
  endif()
endif()

if(CLUMP2D_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB CLUMP2D_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.cpp)
    foreach(src ${CLUMP2D_BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE clump2d_lib benchmark::benchmark)
      target_compile_definitions(${name} PRIVATE CLUMP2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endforeach()
  endif()
endif()

# `cmake --install BUILD [--prefix P]`: P/bin/clump2d, the Python module where P's python3.11 finds
# it (Debian: lib/python3/dist-packages), and P/share/clump2d with cases/ and validation/ (the data
# the binary finds relative to itself, data_dir.cpp), plus the licence and citation.
include(GNUInstallDirs)
install(TARGETS clump2d RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET clump2d_py)
  set(CLUMP2D_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
      "Install directory of the Python module, relative to the prefix (Debian's python3.11 reads lib/python3/dist-packages)")
  install(TARGETS clump2d_py LIBRARY DESTINATION ${CLUMP2D_PYTHON_INSTALL_DIR})
endif()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/cases ${CMAKE_SOURCE_DIR}/validation DESTINATION ${CMAKE_INSTALL_DATADIR}/clump2d
        USE_SOURCE_PERMISSIONS PATTERN __pycache__ EXCLUDE PATTERN .snakemake EXCLUDE)
install(FILES ${CMAKE_SOURCE_DIR}/LICENSE ${CMAKE_SOURCE_DIR}/CITATION.cff ${CMAKE_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
# docs/ beside README.md, so that the README's links (docs/exit-codes.md, docs/image.md, ...) resolve
# in the installed copy too (P/share/doc/clump2d/docs).
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs DESTINATION ${CMAKE_INSTALL_DOCDIR})
