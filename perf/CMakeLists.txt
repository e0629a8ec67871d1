# spoutflow_bench_push: particle-steps/s of the full push of the flagship scene (table to stdout).
add_executable(spoutflow_bench_push bench_push.cpp)
target_link_libraries(spoutflow_bench_push PRIVATE spoutflow_engine)
set_target_properties(spoutflow_bench_push PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# spoutflow_bench_lattice: MLUPS of the D3Q19 lattice on closed cubes vs the STREAM-triad roofline (table to stdout).
add_executable(spoutflow_bench_lattice bench_lattice.cpp)
target_link_libraries(spoutflow_bench_lattice PRIVATE spoutflow_engine)
set_target_properties(spoutflow_bench_lattice PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
