# continuum: finite-volume advection-diffusion-segregation solver on SUNDIALS (physics.md section 4).
add_library(segflow_continuum segregation_flux.cpp terms.cpp line_preconditioner.cpp jacobian_assembly.cpp integrate.cpp serial_vector_ops.cpp steady_solver.cpp sensitivity.cpp exact.cpp flows.cpp accuracy_cost.cpp)
target_include_directories(segflow_continuum PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_continuum PUBLIC segflow_closures PRIVATE
  SUNDIALS::cvodes SUNDIALS::arkode SUNDIALS::kinsol SUNDIALS::sunlinsolspgmr SUNDIALS::nvecserial SUNDIALS::sunmatrixband SUNDIALS::sunlinsolband
  SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu)
target_link_libraries(segflow_continuum PRIVATE Eigen3::Eigen)
segflow_target_defaults(segflow_continuum)
# no fused multiply-adds in the vector arithmetic, so its element-wise results equal SUNDIALS' own
# bit for bit on every CPU (tests/continuum/test_serial_vector_ops.cpp)
set_source_files_properties(serial_vector_ops.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The continuum stage of a scene: the scene -> solver mapping, one closure's prediction with its
# band and Monte Carlo check, and the fields file. Its own target because it reads scenes and
# writes HDF5 through segflow_io; the solver above depends on closures/ only.
add_library(segflow_continuum_scene STATIC scene_setup.cpp prediction.cpp fields_file.cpp scene_timing.cpp)
target_link_libraries(segflow_continuum_scene PUBLIC segflow_continuum segflow_io)
segflow_target_defaults(segflow_continuum_scene)
