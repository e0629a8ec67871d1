# spoutflow_kernels: Kokkos kernels (particle push, integrators, drag, wall impacts, injection, statistics), header-only templates.
add_library(spoutflow_kernels INTERFACE)
target_include_directories(spoutflow_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spoutflow_kernels INTERFACE spoutflow_geometry)
