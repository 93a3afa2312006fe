# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(ctrfe VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the project is a numerical engine; a Debug build is asked for explicitly.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CTRFE_WERROR "Treat warnings as errors (CI)" OFF)
option(CTRFE_BOUNDS_CHECK "Bounds-check View accesses (debug aid, slow)" OFF)
option(CTRFE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CTRFE_BUILD_PERF "Build the Google Benchmark programs" ON)
# The execution layer's backend: "native" (our Serial and OpenMP spaces, the checked device) or
# "kokkos" (dispatch by Kokkos::parallel_for/parallel_reduce on Kokkos Views; docs/execution.md).
# A Kokkos build compiles the device target alone and its tests (CTRFE_DEVICE_ONLY).
set(CTRFE_BACKEND "native" CACHE STRING "Execution-layer backend: native or kokkos")
set_property(CACHE CTRFE_BACKEND PROPERTY STRINGS native kokkos)
if(NOT CTRFE_BACKEND MATCHES "^(native|kokkos)$")
  message(FATAL_ERROR "CTRFE_BACKEND must be native or kokkos, not '${CTRFE_BACKEND}'")
endif()
option(CTRFE_DEVICE_ONLY "Build only the device target (kernels, operators, solvers) and its tests"
       OFF)
if(CTRFE_BACKEND STREQUAL "kokkos")
  set(CTRFE_DEVICE_ONLY ON)
  set(CTRFE_BUILD_PERF OFF)
endif()
# The instruction set to compile for, passed as -march= (x86-64-v3: AVX2 and FMA; native: this
# machine). Empty, the default, leaves the compiler's own default: a binary that runs on any x86-64,
# as CI machines may differ. perf/README.md ("Shell kernels") compares the two.
set(CTRFE_ARCH "" CACHE STRING "Target ISA passed as -march= (empty: the compiler's default)")
if(CTRFE_ARCH)
  add_compile_options(-march=${CTRFE_ARCH})
endif()

# Sanitizers for the whole build, e.g. "address,undefined" (README, "Sanitizers"): every target,
# the tests included, is compiled and linked with -fsanitize=<list>; UBSan findings abort, so a
# test that hits one fails.
set(CTRFE_SANITIZE "" CACHE STRING "Sanitizers passed as -fsanitize= (empty: none)")
if(CTRFE_SANITIZE)
  # GCC's flow analysis under -fsanitize reports maybe-uninitialized falsely (in libstdc++'s
  # <regex> here), which -Werror would turn into a failed build; GCC's manual warns of this.
  add_compile_options(-fsanitize=${CTRFE_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=${CTRFE_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
if(CTRFE_BACKEND STREQUAL "kokkos")
  # Debian's libtrilinos-kokkos-dev (Kokkos 3.4, Serial backend). Its CMake package names include
  # directories that do not exist (/usr/lib/include), so the headers and the library are found
  # directly. SYSTEM: Kokkos' headers warn under C++20, and CI builds with -Werror.
  find_path(KOKKOS_INCLUDE_DIR Kokkos_Core.hpp PATH_SUFFIXES trilinos REQUIRED)
  find_library(KOKKOS_CORE_LIBRARY NAMES trilinos_kokkoscore kokkoscore REQUIRED)
  add_library(ctrfe_kokkos INTERFACE)
  target_include_directories(ctrfe_kokkos SYSTEM INTERFACE ${KOKKOS_INCLUDE_DIR})
  target_link_libraries(ctrfe_kokkos INTERFACE ${KOKKOS_CORE_LIBRARY} ${CMAKE_DL_LIBS})
endif()
if(NOT CTRFE_DEVICE_ONLY)
  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(fcl REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(tomlplusplus REQUIRED)
endif()
# Debian's python3 is the one that sees python3-matplotlib and python3-h5py; a pyenv shim on PATH
# would not, so the plotter is run with this interpreter.
find_program(CTRFE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CTRFE_PYTHON)
  find_program(CTRFE_PYTHON NAMES python3 REQUIRED)
endif()

# Warnings for everything the project compiles; third-party headers come in as SYSTEM.
add_library(ctrfe_warnings INTERFACE)
target_compile_options(ctrfe_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion)
if(CTRFE_WERROR)
  target_compile_options(ctrfe_warnings INTERFACE -Werror)
endif()

add_subdirectory(core)
add_subdirectory(kernels)
add_subdirectory(contact)
# The device target: what a device build (Kokkos, later CUDA or HIP) compiles.
add_library(ctrfe_device INTERFACE)
target_link_libraries(ctrfe_device INTERFACE ctrfe_exec ctrfe_numerics ctrfe_shell
                                             ctrfe_contact_kernels)
if(NOT CTRFE_DEVICE_ONLY)
  add_subdirectory(io)
  add_subdirectory(apps)
endif()

if(CTRFE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CTRFE_BUILD_PERF)
  find_package(benchmark REQUIRED)
  add_subdirectory(perf)
endif()
