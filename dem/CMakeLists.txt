# dem: the sheared bidisperse bed and the virtual-spring force meter (issue 3). The kernels
# (hd.hpp, vec3.hpp, contact.hpp, effects.hpp, integrator.hpp) are header-only and depend on
# <cmath> only, so a CUDA backend can include them; the loops and the measurement are here.
add_library(segflow_dem STATIC particles.cpp neighbor.cpp system.cpp measure.cpp shear_cell.cpp)
target_include_directories(segflow_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_dem PUBLIC OpenMP::OpenMP_CXX PRIVATE PkgConfig::FFTW3)
segflow_target_defaults(segflow_dem)

# Checkpoints (checkpoint.hpp): the file layer of a resumable run. Its own target because it
# writes HDF5 through segflow_io, and the DEM core depends on nothing of ours.
add_library(segflow_dem_checkpoint STATIC checkpoint.cpp)
target_link_libraries(segflow_dem_checkpoint PUBLIC segflow_dem segflow_io)
segflow_target_defaults(segflow_dem_checkpoint)
