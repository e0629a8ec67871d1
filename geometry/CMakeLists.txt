# spoutflow_geometry: exact SDF primitives, CSG and the spout-fluid-bed builder (device-callable, header-only).
add_library(spoutflow_geometry INTERFACE)
target_include_directories(spoutflow_geometry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spoutflow_geometry INTERFACE spoutflow_common)
