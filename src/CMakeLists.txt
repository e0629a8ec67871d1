# spoutflow_engine: scene parsing and validation, the time loop, summaries; `spoutflow`: the CLI.
# scene.cpp (the TOML loader) runs no kernels and toml++ 3.3 does not get through nvcc (cudafe++
# loses a local alias in a generic lambda, marzer/tomlplusplus#213): in a CUDA build the host
# compiler builds it without Kokkos (SPOUTFLOW_HOST_ONLY, see common/kokkos_compat.hpp). Without
# KOKKOS_DEPENDENCE on its command line, Kokkos' launcher leaves it to the host compiler.
# One folder per concern: scene/ (the TOML loader, the key schema, scene -> kernel parameters),
# run/ (the time loop and its set-up), statistics/ (steady state, intervals, results),
# io/ (files: HDF5, atomic writes, checkpoints, snapshots, summaries), fit/ (calibration of scene
# keys against measurements), cli/ (the command line), parallel/ (ranks: the communicator, the
# reductions across ranks).
# Headers are included by name: every folder is on the include path.
set(_spoutflow_src_dirs ${CMAKE_CURRENT_SOURCE_DIR}/scene ${CMAKE_CURRENT_SOURCE_DIR}/run ${CMAKE_CURRENT_SOURCE_DIR}/statistics
    ${CMAKE_CURRENT_SOURCE_DIR}/io ${CMAKE_CURRENT_SOURCE_DIR}/fit ${CMAKE_CURRENT_SOURCE_DIR}/cli
    ${CMAKE_CURRENT_SOURCE_DIR}/parallel)
set(_spoutflow_scene_src scene/scene.cpp)
if("CUDA" IN_LIST Kokkos_DEVICES)
  add_library(spoutflow_scene_host OBJECT scene/scene.cpp)
  target_include_directories(spoutflow_scene_host PRIVATE ${_spoutflow_src_dirs} ${PROJECT_SOURCE_DIR}/common
                             ${PROJECT_SOURCE_DIR}/geometry ${PROJECT_SOURCE_DIR}/kernels ${PROJECT_SOURCE_DIR}/kernels/lattice)
  target_compile_definitions(spoutflow_scene_host PRIVATE SPOUTFLOW_HOST_ONLY)
  target_link_libraries(spoutflow_scene_host PRIVATE tomlplusplus::tomlplusplus spoutflow_warnings)
  set(_spoutflow_scene_src $<TARGET_OBJECTS:spoutflow_scene_host>)
endif()
# The fit's search (Eigen, Debian's libeigen3-dev): host code without Kokkos, so that the host
# compiler builds it in a CUDA build too.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# The communicator (MPI's C API, or a one-rank stand-in): host code without Kokkos, the only file
# that includes mpi.h.
add_library(spoutflow_communicator STATIC parallel/communicator.cpp)
target_include_directories(spoutflow_communicator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/parallel)
target_link_libraries(spoutflow_communicator PRIVATE spoutflow_warnings)
if(SPOUTFLOW_WITH_MPI)
  target_link_libraries(spoutflow_communicator PRIVATE MPI::MPI_C)   # a static library: the link reaches its users
  target_compile_definitions(spoutflow_communicator PRIVATE SPOUTFLOW_HAVE_MPI)
endif()
add_library(spoutflow_calibration STATIC fit/calibration.cpp)
target_include_directories(spoutflow_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fit)
target_link_libraries(spoutflow_calibration PUBLIC Eigen3::Eigen PRIVATE spoutflow_warnings)
# HDF5 (C API, Debian's libhdf5-dev) for snapshots and checkpoints.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(spoutflow_engine STATIC ${_spoutflow_scene_src} scene/scene_setup.cpp scene/scene_keys.cpp
            run/simulation.cpp run/simulation_float.cpp run/simulation_double.cpp run/one_pass_float.cpp run/one_pass_double.cpp
            io/summary.cpp io/hdf5_file.cpp io/atomic_file.cpp io/snapshot.cpp io/checkpoint.cpp io/output_folder.cpp
            parallel/frame_gather.cpp
            cli/sweep.cpp fit/fit_problem.cpp)
target_include_directories(spoutflow_engine PUBLIC ${_spoutflow_src_dirs})
target_include_directories(spoutflow_engine SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(spoutflow_engine PUBLIC spoutflow_kernels spoutflow_calibration spoutflow_communicator tomlplusplus::tomlplusplus PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(spoutflow_engine PRIVATE ${HDF5_C_DEFINITIONS})
target_compile_definitions(spoutflow_engine PUBLIC SPOUTFLOW_VERSION="${PROJECT_VERSION}")

add_executable(spoutflow cli/main.cpp)
target_link_libraries(spoutflow PRIVATE spoutflow_engine CLI11::CLI11)
set_target_properties(spoutflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
