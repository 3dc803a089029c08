cmake_minimum_required(VERSION 3.25)
project(segflow VERSION 0.1.0 LANGUAGES C CXX)   # C: SUNDIALS' OpenMP targets need OpenMP_C (toolchain.md P1)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SEGFLOW_NATIVE "Tune for this CPU (-march=native); the binary may not run elsewhere" OFF)
option(SEGFLOW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SEGFLOW_WERROR "Treat warnings in segflow's own code as errors" OFF)

set(SEGFLOW_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(SEGFLOW_WERROR)
  list(APPEND SEGFLOW_WARNINGS -Werror)
endif()
if(SEGFLOW_NATIVE)
  add_compile_options($<$<COMPILE_LANGUAGE:C,CXX>:-march=native>)
endif()
if(SEGFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies (Debian 12 packages; see README "Set-up") ---------------------------------
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS
  cvode arkode kinsol nvecserial sunmatrixband sunmatrixdense sunmatrixsparse
  sunlinsolband sunlinsoldense sunlinsolklu sunlinsolspgmr)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Optional engines: detected, never required.
include(CheckLanguage)
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  message(STATUS "segflow: CUDA compiler found (${CMAKE_CUDA_COMPILER}); no CUDA backend is built yet")
endif()
find_package(MPI COMPONENTS CXX QUIET)
message(STATUS "segflow: MPI found: ${MPI_CXX_FOUND} (optional)")

# --- version and git revision, refreshed at every build ---------------------------------------
set(SEGFLOW_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/segflow_version.cpp)
add_custom_target(segflow_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${SEGFLOW_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version_stamp.cmake
  BYPRODUCTS ${SEGFLOW_VERSION_CPP}
  COMMENT "segflow: stamping version and git revision")

function(segflow_target_defaults tgt)
  target_compile_options(${tgt} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${SEGFLOW_WARNINGS}>)
endfunction()

add_subdirectory(closures)
add_subdirectory(dem)
add_subdirectory(continuum)
add_subdirectory(io)
add_subdirectory(report)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
