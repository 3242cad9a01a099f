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

add_compile_options(-Wall -Wextra)

find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP)

# One library for the core and every effect (STYLE.md): the CLI, the tests and the Python module
# all link it, so they run the same code. Sources are globbed so that adding an effect is one file
# pair plus one row in plugin/registry.cpp.
file(GLOB CLUMP2D_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/standalone/core/*.cpp
  ${CMAKE_SOURCE_DIR}/standalone/geometry/*.cpp
  ${CMAKE_SOURCE_DIR}/standalone/shapes/*.cpp
  ${CMAKE_SOURCE_DIR}/standalone/biaxial/*.cpp
  ${CMAKE_SOURCE_DIR}/plugin/*.cpp)
list(FILTER CLUMP2D_LIB_SOURCES EXCLUDE REGEX ".*/plugin/python_module\\.cpp$")
add_library(clump2d_lib STATIC ${CLUMP2D_LIB_SOURCES})
target_include_directories(clump2d_lib PUBLIC ${CMAKE_SOURCE_DIR}/standalone ${CMAKE_SOURCE_DIR})
target_link_libraries(clump2d_lib PUBLIC PkgConfig::TOMLPP nlohmann_json::nlohmann_json Eigen3::Eigen Boost::headers)
if(OpenMP_CXX_FOUND)
  target_link_libraries(clump2d_lib PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_definitions(clump2d_lib PUBLIC CLUMP2D_VERSION="${PROJECT_VERSION}"
  CLUMP2D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

file(GLOB CLUMP2D_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/standalone/cli/*.cpp)
add_executable(clump2d ${CLUMP2D_CLI_SOURCES})
target_link_libraries(clump2d PRIVATE clump2d_lib CLI11::CLI11)

# libFuzzer targets for the scene and outline readers (fuzz/; clang++ only, instruments the library).
option(CLUMP2D_FUZZ "Build the libFuzzer targets in fuzz/ (needs -DCMAKE_CXX_COMPILER=clang++)" OFF)
if(CLUMP2D_FUZZ AND EXISTS ${CMAKE_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

if(CLUMP2D_BUILD_PYTHON AND EXISTS ${CMAKE_SOURCE_DIR}/plugin/python_module.cpp)
  # YADE runs on Debian's /usr/bin/python3.11, not on whatever python3 is first on PATH.
  set(Python_EXECUTABLE /usr/bin/python3.11 CACHE FILEPATH "Interpreter the module is built for")
  find_package(Python 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(clump2d_py ${CMAKE_SOURCE_DIR}/plugin/python_module.cpp)
  target_link_libraries(clump2d_py PRIVATE clump2d_lib)
  set_target_properties(clump2d_py PROPERTIES OUTPUT_NAME clump2d LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
endif()

if(CLUMP2D_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One executable per tests/test_<thing>.cpp. The label comes from the file name prefix so that
  # cross-engine and stability suites can be run alone: `ctest -L yade`, `-L liggghts`, `-L stability`.
  file(GLOB CLUMP2D_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
  foreach(src ${CLUMP2D_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    set(label unit)
    foreach(prefix yade liggghts stability biaxial shapes cli)
      if(name MATCHES "^test_${prefix}")
        set(label ${prefix})
      endif()
    endforeach()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE clump2d_lib GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE CLUMP2D_BINARY_DIR="${CMAKE_BINARY_DIR}")
    # Passive OpenMP waiting: ctest runs tests side by side, and spinning threads of a threaded test
    # would starve the others (results do not depend on it, only the time).
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT OMP_WAIT_POLICY=PASSIVE DISCOVERY_TIMEOUT 60)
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
    endforeach()
  endif()
endif()
