# closures: pure math (force models, pressure partitions, intruder limits, c_crit, fitting). No I/O.
add_library(segflow_closures closure.cpp intruder.cpp fit.cpp statistics.cpp drag.cpp)
target_include_directories(segflow_closures PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_closures PRIVATE Eigen3::Eigen)
segflow_target_defaults(segflow_closures)
