# app: the segflow executable (command-line front end over every stage).
add_library(segflow_app STATIC common.cpp cmd_closure.cpp cmd_scene.cpp cmd_solve.cpp cmd_bench_continuum.cpp cmd_calibrate.cpp cmd_dem.cpp cmd_bench.cpp cmd_report.cpp cmd_pipeline.cpp cmd_segregate.cpp cmd_transport.cpp)
target_include_directories(segflow_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_app PUBLIC segflow_io segflow_closures segflow_calibrate segflow_validate segflow_continuum segflow_continuum_scene CLI11::CLI11 segflow_dem segflow_dem_checkpoint segflow_dem_gpu segflow_report)
# `segflow pipeline` falls back to the source tree's cases/ when run from elsewhere.
target_compile_definitions(segflow_app PRIVATE SEGFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
segflow_target_defaults(segflow_app)

add_executable(segflow main.cpp)
target_link_libraries(segflow PRIVATE segflow_app)
segflow_target_defaults(segflow)
