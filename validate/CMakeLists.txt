# validate: predictions set against the DEM they were calibrated from, with every transport
# coefficient measured in that DEM (the free-segregation test).
add_library(segflow_validate STATIC free_segregation_test.cpp)
target_include_directories(segflow_validate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_validate PUBLIC segflow_calibrate segflow_continuum segflow_io segflow_dem segflow_dem_scene
                      segflow_closures)
segflow_target_defaults(segflow_validate)
