# report: segflow's HDF5 results -> numbers (here, C++) -> figures (plot_report.py, matplotlib;
# it only draws) -> one self-contained index.html.
add_library(segflow_report STATIC inputs.cpp sections.cpp html.cpp report.cpp)
target_include_directories(segflow_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_report PUBLIC segflow_io segflow_closures PRIVATE tomlplusplus::tomlplusplus)
# The script travels beside the executable (build/share/segflow); the source copy is the fallback.
configure_file(plot_report.py ${CMAKE_BINARY_DIR}/share/segflow/plot_report.py COPYONLY)
target_compile_definitions(segflow_report PRIVATE
  SEGFLOW_REPORT_SCRIPT_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/plot_report.py")
segflow_target_defaults(segflow_report)
