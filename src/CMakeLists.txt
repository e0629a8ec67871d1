# spoutflow_engine: scene parsing and validation, the time loop, summaries; `spoutflow`: the CLI.
add_library(spoutflow_engine STATIC scene.cpp scene_setup.cpp simulation.cpp summary.cpp)
target_include_directories(spoutflow_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spoutflow_engine PUBLIC spoutflow_kernels tomlplusplus::tomlplusplus)
target_compile_definitions(spoutflow_engine PUBLIC SPOUTFLOW_VERSION="${PROJECT_VERSION}")

add_executable(spoutflow main.cpp)
target_link_libraries(spoutflow PRIVATE spoutflow_engine CLI11::CLI11)
set_target_properties(spoutflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
