find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(segflow_test_main OBJECT test_main.cpp)
target_link_libraries(segflow_test_main PUBLIC Catch2::Catch2)

add_executable(segflow_tests
  closures/test_closures.cpp closures/test_fit.cpp closures/test_statistics.cpp closures/test_drag.cpp calibrate/test_replicas.cpp calibrate/test_coverage.cpp calibrate/test_extrapolation.cpp calibrate/test_stationarity.cpp
  io/test_scene.cpp io/test_h5.cpp io/test_closure_io.cpp io/test_drag_io.cpp
  app/test_cli.cpp app/test_transport.cpp app/test_calibrate.cpp app/test_report.cpp app/test_solve_cli.cpp)
target_link_libraries(segflow_tests PRIVATE segflow_test_main segflow_app segflow_calibrate segflow_dem segflow_io segflow_closures Catch2::Catch2)
target_compile_definitions(segflow_tests PRIVATE
  SEGFLOW_BIN="$<TARGET_FILE:segflow>" SEGFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(MPI_CXX_FOUND)
  target_compile_definitions(segflow_tests PRIVATE SEGFLOW_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(segflow_tests segflow)
segflow_target_defaults(segflow_tests)
# A build without MPI reports the mpirun test as skipped, never as passed.
catch_discover_tests(segflow_tests PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: segflow was built without MPI")

add_executable(segflow_continuum_tests continuum/test_continuum.cpp continuum/test_hard_cases.cpp continuum/test_tumbler.cpp
  continuum/test_steady_solver.cpp continuum/test_uncertainty.cpp continuum/test_serial_vector_ops.cpp)
target_link_libraries(segflow_continuum_tests PRIVATE segflow_test_main segflow_continuum segflow_continuum_scene segflow_closures Catch2::Catch2
  SUNDIALS::nvecserial)
target_include_directories(segflow_continuum_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(segflow_continuum_tests PRIVATE SEGFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
segflow_target_defaults(segflow_continuum_tests)
catch_discover_tests(segflow_continuum_tests)

# DEM tests: their own executable so the DEM builds and runs apart from the rest.
add_executable(segflow_dem_tests
  dem/test_contact.cpp dem/test_integrator.cpp dem/test_neighbor.cpp dem/test_effects.cpp dem/test_physics.cpp
  dem/test_checkpoint.cpp dem/test_statistics.cpp dem/test_backend.cpp dem/test_bumpy.cpp dem/test_free_segregation.cpp dem/test_transport.cpp dem/test_lammps.cpp)
target_link_libraries(segflow_dem_tests PRIVATE segflow_test_main segflow_dem segflow_dem_scene segflow_dem_checkpoint segflow_dem_gpu segflow_io Catch2::Catch2)
target_include_directories(segflow_dem_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(segflow_dem_tests PRIVATE
  SEGFLOW_BIN="$<TARGET_FILE:segflow>" SEGFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(segflow_dem_tests segflow)
segflow_target_defaults(segflow_dem_tests)
catch_discover_tests(segflow_dem_tests TEST_SPEC "~[physics]~[gpu]~[lammps]~[lammps_replicas]"
                     PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: a CUDA device is present")
# The CUDA backend on the device: reported as skipped where no GPU is present.
catch_discover_tests(segflow_dem_tests TEST_SPEC "[gpu]" PROPERTIES LABELS gpu TIMEOUT 600
                     SKIP_REGULAR_EXPRESSION "SKIPPED: no CUDA device")
# Through LAMMPS (Debian's lammps package): reported as skipped where lmp is not installed.
catch_discover_tests(segflow_dem_tests TEST_SPEC "[lammps]" PROPERTIES LABELS lammps TIMEOUT 300
                     SKIP_REGULAR_EXPRESSION "SKIPPED: lmp not found")
# Both engines over replica beds (a few minutes): label "physics" too, so it runs in the Release suite only.
catch_discover_tests(segflow_dem_tests TEST_SPEC "[lammps_replicas]" PROPERTIES LABELS "lammps;physics" TIMEOUT 900
                     SKIP_REGULAR_EXPRESSION "SKIPPED: lmp not found")
# The end-to-end shear cell (a few minutes on 2 cores): label "physics" so CI can schedule it.
catch_discover_tests(segflow_dem_tests TEST_SPEC "[physics]" PROPERTIES LABELS physics TIMEOUT 600)

# Bad input, fuzzed: 1 000 seeded mutants of the scenes, closure files, fit CSV and report inputs
# through the commands that read them; any crash, hang, exit other than 0/2 or file left by an exit 2
# fails it (tests/fuzz/fuzz_inputs.py prints the failing mutants). SEGFLOW_FUZZ_SEED picks the set.
# Debian's python3 (numpy, matplotlib), for the fuzzer and the browser check.
find_program(SEGFLOW_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(SEGFLOW_FUZZ_SEED 1 CACHE STRING "seed of the input fuzzer's mutants")
set(SEGFLOW_FUZZ_MUTANTS 1000 CACHE STRING "how many mutants the input fuzzer runs")
if(SEGFLOW_PYTHON)
  add_test(NAME fuzz_inputs
           COMMAND ${SEGFLOW_PYTHON} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_inputs.py --segflow $<TARGET_FILE:segflow>
                   --mutants ${SEGFLOW_FUZZ_MUTANTS} --seed ${SEGFLOW_FUZZ_SEED} --keep ${CMAKE_CURRENT_BINARY_DIR}/fuzz_failures)
  set_tests_properties(fuzz_inputs PROPERTIES LABELS fuzz TIMEOUT 1800)
else()
  # registered all the same, so a machine without Debian's python3 reports it skipped, never absent
  add_test(NAME fuzz_inputs COMMAND sh -c "echo 'SKIPPED: /usr/bin/python3 not found'; exit 77")
  set_tests_properties(fuzz_inputs PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77)
endif()

# A check in Debian's python3, registered all the same where it is missing (reported skipped, exit
# 77, never absent); a check may itself exit 77 when a module it needs is missing.
function(segflow_python_check name)
  if(SEGFLOW_PYTHON)
    add_test(NAME ${name} COMMAND ${SEGFLOW_PYTHON} ${ARGN})
  else()
    add_test(NAME ${name} COMMAND sh -c "echo 'SKIPPED: /usr/bin/python3 not found'; exit 77")
  endif()
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

# The include graph between the top-level folders follows docs/architecture.md's layers (no
# cycle can come back), and every docs/ section a source comment cites exists.
segflow_python_check(layering ${PROJECT_SOURCE_DIR}/tests/layering/check_layers.py ${PROJECT_SOURCE_DIR})

# Every shipped dataset's regeneration command (calibrate/data/datasets.toml) resolves to the
# scene the dataset stores.
segflow_python_check(dataset_commands ${PROJECT_SOURCE_DIR}/tests/calibrate/check_dataset_commands.py
                     $<TARGET_FILE:segflow> ${PROJECT_SOURCE_DIR})

# A sweep's points carried without their snapshots (scripts/carry_points.py) are reused by hash.
segflow_python_check(carry_points ${PROJECT_SOURCE_DIR}/tests/calibrate/check_carry_points.py
                     $<TARGET_FILE:segflow> ${PROJECT_SOURCE_DIR})

# The report in a real browser (headless Chromium): figures load and fit, tables present, no
# sideways scrolling at 500 px. Skipped (exit 77, counted as skipped) where Chromium is missing;
# `scripts/setup.sh test` (CI) installs it.
if(SEGFLOW_PYTHON)
  add_test(NAME report_in_browser
           COMMAND ${SEGFLOW_PYTHON} ${PROJECT_SOURCE_DIR}/tests/browser/check_report.py --segflow $<TARGET_FILE:segflow>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/report_in_browser --input ${PROJECT_SOURCE_DIR}/tests/data/report
                   --input ${PROJECT_SOURCE_DIR}/calibrate/data)
  set_tests_properties(report_in_browser PROPERTIES LABELS browser TIMEOUT 600 SKIP_RETURN_CODE 77)
else()
  add_test(NAME report_in_browser COMMAND sh -c "echo 'SKIPPED: /usr/bin/python3 not found'; exit 77")
  set_tests_properties(report_in_browser PROPERTIES LABELS browser SKIP_RETURN_CODE 77)
endif()
