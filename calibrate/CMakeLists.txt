# calibrate: turning DEM runs into calibration points and closures (replicas, sweeps, studies).
add_library(segflow_calibrate replicas.cpp)
target_include_directories(segflow_calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_calibrate PUBLIC segflow_closures)
segflow_target_defaults(segflow_calibrate)
