# spoutflow_kernels: Kokkos kernels (particle push, integrators, drag, wall impacts, injection, statistics), header-only
# templates; lattice/ holds the gas lattice family (D3Q19 core, collisions, geometry and walls, units, solver, slabs,
# the particles' deposit and the zone means).
add_library(spoutflow_kernels INTERFACE)
target_include_directories(spoutflow_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/lattice)
target_link_libraries(spoutflow_kernels INTERFACE spoutflow_geometry)
# sqrt need not set errno (nothing here reads it): without this GCC guards every sqrt with a
# branch to the libm call, which keeps the lattice's cell loop from vectorising. Results unchanged.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(spoutflow_kernels INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno>)
endif()
