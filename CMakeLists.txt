cmake_minimum_required(VERSION 3.18)
project(sphimpact LANGUAGES CXX)

option(SPHIMPACT_BUILD_PYTHON "Build the pybind11 extension sphimpact._core" OFF)
option(SPHIMPACT_BUILD_TESTS "Build the GoogleTest unit tests of the C++ core" OFF)
option(SPHIMPACT_ARCH_NATIVE "Compile for this machine's CPU (-march=native); not portable" OFF)
# One run over several processes (cpp/sphimpact/distributed/): AUTO builds it where MPI is found,
# ON requires it, OFF leaves every MPI call out of the build.
set(SPHIMPACT_MPI AUTO CACHE STRING "Build the MPI decomposition: AUTO, ON or OFF")
set_property(CACHE SPHIMPACT_MPI PROPERTY STRINGS AUTO ON OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.3 CONFIG QUIET)
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "Eigen 3 not found. Install it: Debian/Ubuntu `apt-get install libeigen3-dev` "
                      "(or run `make test`, which installs it).")
endif()
find_package(OpenMP COMPONENTS CXX)
set(SPHIMPACT_HAS_MPI OFF)
if(NOT SPHIMPACT_MPI STREQUAL "OFF")
  if(SPHIMPACT_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS CXX)
  else()
    find_package(MPI QUIET COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    set(SPHIMPACT_HAS_MPI ON)
  endif()
endif()
message(STATUS "sphimpact: MPI decomposition ${SPHIMPACT_HAS_MPI}")

# The core is header-only templates plus a few translation units.
add_library(sphimpact_core STATIC
  cpp/sphimpact/kernels/Kernels.cpp
  cpp/sphimpact/neighbours/CellList.cpp
  cpp/sphimpact/solver/Simulation.cpp
  cpp/sphimpact/solver/SimulationChecks.cpp
  cpp/sphimpact/distributed/SimulationRanks.cpp
  cpp/sphimpact/distributed/TotalLagrangianRanks.cpp
  cpp/sphimpact/solver/Checkpoint.cpp
  cpp/sphimpact/contact/BodyContact.cpp
  cpp/sphimpact/solver/updated_lagrangian/UpdatedLagrangian.cpp
  cpp/sphimpact/solver/updated_lagrangian/UpdatedLagrangianState.cpp
  cpp/sphimpact/solver/total_lagrangian/PairStore.cpp
  cpp/sphimpact/solver/total_lagrangian/TotalLagrangian.cpp
  cpp/sphimpact/solver/total_lagrangian/TotalLagrangianState.cpp
  cpp/sphimpact/solver/total_lagrangian/QuadraticWeights.cpp
  cpp/sphimpact/solver/total_lagrangian/TLForcePass.cpp
  cpp/sphimpact/solver/total_lagrangian/TLFusedStep.cpp
  cpp/sphimpact/fracture/TotalLagrangianDamage.cpp
  cpp/sphimpact/fracture/NonlocalAverage.cpp
  cpp/sphimpact/fracture/UpdatedLagrangianDamage.cpp
  cpp/sphimpact/beam/FibreBeam.cpp)
if(SPHIMPACT_HAS_MPI)
  target_sources(sphimpact_core PRIVATE cpp/sphimpact/distributed/MpiDomain.cpp)
  target_link_libraries(sphimpact_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(sphimpact_core PUBLIC SPHIMPACT_HAS_MPI)
endif()
target_include_directories(sphimpact_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(sphimpact_core PUBLIC Eigen3::Eigen)
target_compile_options(sphimpact_core PUBLIC -Wall -Wextra)
# Position-independent code with default visibility makes every function that is not inline,
# template instances included, interposable: g++ then neither inlines it nor calls it directly, and
# per-particle calls of the hot loops (the TL gradient, load_sym) went through the PLT. Nothing of
# the core needs exporting: the module and the tests link it statically.
set_target_properties(sphimpact_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sphimpact_core PUBLIC OpenMP::OpenMP_CXX)
endif()
if(SPHIMPACT_ARCH_NATIVE)
  target_compile_options(sphimpact_core PUBLIC -march=native)
endif()
# Eigen's small fixed-size operations always inlined: left to g++'s inliner they go out of line
# wherever a translation unit's inlining budget runs out, and which hot loop that hits shifts
# with unrelated edits.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_definitions(sphimpact_core PUBLIC "EIGEN_STRONG_INLINE=__attribute__((always_inline)) inline")
endif()

if(SPHIMPACT_BUILD_PYTHON)
  find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    cpp/bindings/module.cpp
    cpp/bindings/kernels.cpp
    cpp/bindings/neighbours.cpp
    cpp/bindings/materials.cpp
    cpp/bindings/solver.cpp
    cpp/bindings/beam.cpp
    cpp/bindings/fracture.cpp
    cpp/bindings/distributed.cpp)
  target_link_libraries(_core PRIVATE sphimpact_core)
  install(TARGETS _core LIBRARY DESTINATION sphimpact)
endif()

if(SPHIMPACT_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    message(FATAL_ERROR "GoogleTest not found. Install it: Debian/Ubuntu `apt-get install libgtest-dev`.")
  endif()
  enable_testing()
  add_executable(sphimpact_cpp_tests
    tests/cpp/test_kernels.cpp
    tests/cpp/test_neighbours.cpp
    tests/cpp/test_materials.cpp
    tests/cpp/test_strength.cpp
    tests/cpp/test_contact.cpp
    tests/cpp/test_geometry.cpp
    tests/cpp/test_solver.cpp
    tests/cpp/test_options.cpp
    tests/cpp/test_checkpoint.cpp
    tests/cpp/test_pair_store.cpp
    tests/cpp/test_thread_range.cpp
    tests/cpp/test_wavefront.cpp
    tests/cpp/test_beam.cpp
    tests/cpp/test_fracture.cpp
    tests/cpp/test_nonlocal.cpp
    tests/cpp/test_viscosity_switch.cpp
    tests/cpp/test_distributed.cpp)
  target_link_libraries(sphimpact_cpp_tests PRIVATE sphimpact_core GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(sphimpact_cpp_tests)
  # Runs over two ranks against the same runs serially, in one program (its own main: MPI_Init).
  if(SPHIMPACT_HAS_MPI)
    add_executable(sphimpact_mpi_tests tests/cpp/test_distributed_mpi.cpp)
    target_link_libraries(sphimpact_mpi_tests PRIVATE sphimpact_core GTest::gtest)
    add_test(NAME DistributedMpi.TwoRanks
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --bind-to none
                     ${MPIEXEC_PREFLAGS} $<TARGET_FILE:sphimpact_mpi_tests> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(DistributedMpi.TwoRanks PROPERTIES TIMEOUT 300 ENVIRONMENT
      "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_oob_tcp_if_include=lo;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_mpi_yield_when_idle=1;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
  endif()
endif()
