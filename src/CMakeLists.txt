# spoutflow_engine: scene parsing and validation, the time loop, summaries; `spoutflow`: the CLI.
# scene.cpp (the TOML loader) runs no kernels and toml++ 3.3 does not get through nvcc (cudafe++
# loses a local alias in a generic lambda, marzer/tomlplusplus#213): in a CUDA build the host
# compiler builds it without Kokkos (SPOUTFLOW_HOST_ONLY, see common/kokkos_compat.hpp). Without
# KOKKOS_DEPENDENCE on its command line, Kokkos' launcher leaves it to the host compiler.
set(_spoutflow_scene_src scene.cpp)
if("CUDA" IN_LIST Kokkos_DEVICES)
  add_library(spoutflow_scene_host OBJECT scene.cpp)
  target_include_directories(spoutflow_scene_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common
                             ${PROJECT_SOURCE_DIR}/geometry ${PROJECT_SOURCE_DIR}/kernels)
  target_compile_definitions(spoutflow_scene_host PRIVATE SPOUTFLOW_HOST_ONLY)
  target_link_libraries(spoutflow_scene_host PRIVATE tomlplusplus::tomlplusplus spoutflow_warnings)
  set(_spoutflow_scene_src $<TARGET_OBJECTS:spoutflow_scene_host>)
endif()
# HDF5 (C API, Debian's libhdf5-dev) for snapshots and checkpoints.
enable_language(C)   # FindHDF5 probes its wrapper with a C file
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(spoutflow_engine STATIC ${_spoutflow_scene_src} scene_setup.cpp simulation.cpp simulation_float.cpp simulation_double.cpp summary.cpp scene_keys.cpp
            hdf5_file.cpp atomic_file.cpp snapshot.cpp checkpoint.cpp output_folder.cpp sweep.cpp)
target_include_directories(spoutflow_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(spoutflow_engine SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(spoutflow_engine PUBLIC spoutflow_kernels tomlplusplus::tomlplusplus PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(spoutflow_engine PRIVATE ${HDF5_C_DEFINITIONS})
target_compile_definitions(spoutflow_engine PUBLIC SPOUTFLOW_VERSION="${PROJECT_VERSION}")

add_executable(spoutflow main.cpp)
target_link_libraries(spoutflow PRIVATE spoutflow_engine CLI11::CLI11)
set_target_properties(spoutflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
