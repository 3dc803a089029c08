# calibrate: DEM runs to calibration points and closures -- sweeps over concentrations, size ratios
# and shear rates with independent replicas, the studies of what accuracy costs, and the fits.
add_library(segflow_calibrate STATIC dem_run_file.cpp transport.cpp replicas.cpp coverage.cpp extrapolation.cpp stationarity.cpp sweep.cpp study.cpp calibration.cpp mpi_session.cpp)
target_include_directories(segflow_calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_calibrate PUBLIC segflow_closures segflow_io segflow_dem segflow_dem_scene)
# MPI sweeps (`mpirun -np N segflow calibrate`) when Open MPI (or another MPI) is found.
if(MPI_CXX_FOUND)
  target_link_libraries(segflow_calibrate PRIVATE MPI::MPI_CXX)
  target_compile_definitions(segflow_calibrate PRIVATE SEGFLOW_HAVE_MPI=1)
endif()
segflow_target_defaults(segflow_calibrate)
