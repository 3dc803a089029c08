# dem: the sheared bidisperse bed and the virtual-spring force meter. The kernels
# (hd.hpp, vec3.hpp, contact.hpp, effects.hpp, integrator.hpp) are header-only and depend on
# <cmath> only, so a CUDA backend can include them; the loops and the measurement are here.
add_library(segflow_dem STATIC particles.cpp neighbor.cpp glued_wall.cpp system.cpp measure.cpp shear_cell.cpp free_segregation.cpp transport.cpp throughput.cpp lammps_contact.cpp lammps_scene.cpp)
target_include_directories(segflow_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_dem PUBLIC OpenMP::OpenMP_CXX PRIVATE PkgConfig::FFTW3)
segflow_target_defaults(segflow_dem)
# The batched contact loop (system.cpp) vectorizes only when sqrt need not set errno and a
# select may evaluate both arms; nothing here reads errno or traps on floating-point flags.
target_compile_options(segflow_dem PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno -fno-trapping-math>)

# Checkpoints (checkpoint.hpp): the file layer of a resumable run. Its own target because it
# writes HDF5 through segflow_io, and the DEM core depends on nothing of ours.
# The scene's [dem] keys as a shear-cell protocol (needs io's Scene).
add_library(segflow_dem_scene STATIC scene_spec.cpp)
target_link_libraries(segflow_dem_scene PUBLIC segflow_dem segflow_io)
segflow_target_defaults(segflow_dem_scene)

add_library(segflow_dem_checkpoint STATIC checkpoint.cpp)
target_link_libraries(segflow_dem_checkpoint PUBLIC segflow_dem segflow_io)
segflow_target_defaults(segflow_dem_checkpoint)

# Accelerators (cuda/backend.hpp): the CUDA backend when SEGFLOW_HAVE_CUDA (root CMakeLists.txt),
# otherwise a stub that refuses --device gpu with the reason; always the host emulation of the
# backend's engine, which the CPU tests run.
if(SEGFLOW_HAVE_CUDA)
  add_library(segflow_dem_gpu STATIC cuda/emulation.cpp cuda/backend.cu)
  # Extended lambdas: the engine's kernels are __host__ __device__ lambdas (engine.hpp).
  target_compile_options(segflow_dem_gpu PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda>)
  target_link_libraries(segflow_dem_gpu PUBLIC segflow_dem CUDA::cudart_static)  # static: no libcudart to find at run time
  target_compile_definitions(segflow_dem_gpu PUBLIC SEGFLOW_HAVE_CUDA=1)
else()
  add_library(segflow_dem_gpu STATIC cuda/emulation.cpp cuda/no_cuda.cpp)
  target_link_libraries(segflow_dem_gpu PUBLIC segflow_dem)
endif()
segflow_target_defaults(segflow_dem_gpu)
