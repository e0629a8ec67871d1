# spoutflow_common: the Kokkos compatibility header and the device-callable Vec3.
add_library(spoutflow_common INTERFACE)
target_include_directories(spoutflow_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spoutflow_common INTERFACE Kokkos::kokkos spoutflow_warnings)
