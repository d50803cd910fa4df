cmake_minimum_required(VERSION 3.25)
project(erythro VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the physics is only worth running optimized.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into shared objects (the Python module, consumers' plugins).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(ERYTHRO_NATIVE "Use AVX2 and FMA (-march=x86-64-v3, any x86 CPU since 2013)" ON)
option(ERYTHRO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ERYTHRO_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(ERYTHRO_FUZZ "Build only the libFuzzer targets of fuzz/ (clang; scripts/fuzz.sh)" OFF)

# Sanitizers (scripts/sanitize.sh, CMakePresets.json "asan"): a list such as "address;undefined".
# Used with CMAKE_BUILD_TYPE=RelWithDebInfo and NDEBUG removed, so asserts (and Eigen's bounds
# checks) stay on while the code stays optimized (Eigen is unusably slow at -O0).
set(ERYTHRO_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address;undefined")
if(ERYTHRO_SANITIZE)
  list(JOIN ERYTHRO_SANITIZE "," _erythro_sanitizers)
  add_compile_options(-fsanitize=${_erythro_sanitizers} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${_erythro_sanitizers})
  if("undefined" IN_LIST ERYTHRO_SANITIZE)
    add_compile_options(-fno-sanitize-recover=undefined)
    add_link_options(-fno-sanitize-recover=undefined)
  endif()
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra)
# x86-64-v3 rather than -march=native: the same code on every machine of a kind, and no AVX-512
# (GCC 12 raises false -Wmaybe-uninitialized warnings in Eigen's AVX-512 reductions).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=x86-64-v3 ERYTHRO_HAS_X86_64_V3)
if(ERYTHRO_NATIVE AND ERYTHRO_HAS_X86_64_V3)
  add_compile_options(-march=x86-64-v3)
endif()

# A fuzzing build (scripts/fuzz.sh) builds only the readers' libFuzzer targets, so it needs
# only their dependencies (CGAL for the self-intersection check; no CHOLMOD or OpenMP under
# clang).
if(ERYTHRO_FUZZ)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(tomlplusplus 3 REQUIRED)
  find_package(CGAL REQUIRED)
  add_subdirectory(fuzz)
  return()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ceres 2 REQUIRED)  # calibration's Levenberg-Marquardt (studies/calibration.cpp)
# Debian's Ceres links ATLAS's Fortran BLAS (libf77blas): whichever BLAS comes first in the
# program's library list serves every dgemm, CHOLMOD's included, and ATLAS's made Newton 2x
# slower. studies/CMakeLists.txt puts the system BLAS (libblas.so.3, OpenBLAS by
# scripts/setup.sh) first.
find_package(CGAL REQUIRED)
find_package(CLI11 REQUIRED)  # the program's flags (app/ only)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)  # scene files
# SuiteSparse 5.x on Debian 12 ships no CMake package: find CHOLMOD directly.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)

# Layers, one target per folder; dependencies point one way:
# app (the program) -> studies -> minimizers -> core -> mesh -> base.
# Each library is also erythro::<folder>, in the build tree and in the installed package.
function(erythro_library name)
  add_library(erythro::${name} ALIAS erythro_${name})
  set_target_properties(erythro_${name} PROPERTIES EXPORT_NAME ${name})
  # Headers include each other as "core/energy.hpp": installed under include/erythro/, so that
  # consumers write either that or <erythro/core/energy.hpp>.
  target_include_directories(erythro_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/erythro>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # Eigen's objects are aligned for the instruction set they were compiled for: code that shares
  # them with the libraries must be compiled for the same one.
  if(ERYTHRO_NATIVE AND ERYTHRO_HAS_X86_64_V3)
    target_compile_options(erythro_${name} INTERFACE $<INSTALL_INTERFACE:-march=x86-64-v3>)
  endif()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${name}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/erythro/${name}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "data" EXCLUDE PATTERN "scenes" EXCLUDE)
endfunction()
include(GNUInstallDirs)
# Installed where Debian's python3 looks for packages (relative to the prefix: /usr/local gives
# /usr/local/lib/python3/dist-packages, on sys.path of Debian's python3); `erythro sweep` finds
# the package there from the program's folder.
set(ERYTHRO_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "where `cmake --install` puts the Python package erythro/ (relative to the prefix)")
add_subdirectory(base)
add_subdirectory(mesh)
add_subdirectory(core)
add_subdirectory(minimizers)
add_subdirectory(studies)
add_subdirectory(app)
include(cmake/install.cmake)
# The Python module (python/, docs/python.md); needs pybind11 (scripts/setup.sh installs it).
# Not in sanitizer builds: an instrumented extension does not load into an uninstrumented python.
option(ERYTHRO_BUILD_PYTHON "Build the Python module (pybind11)" ON)
if(ERYTHRO_BUILD_PYTHON AND NOT ERYTHRO_SANITIZE)
  add_subdirectory(python)
endif()

if(ERYTHRO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ERYTHRO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
