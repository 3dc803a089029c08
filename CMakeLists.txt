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
  cvodes arkode kinsol nvecserial sunmatrixband sunmatrixdense sunmatrixsparse
  sunlinsolband sunlinsoldense sunlinsolklu sunlinsolspgmr)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Optional engines: detected, never required.
# The DEM's CUDA backend (dem/cuda/): SEGFLOW_CUDA = AUTO builds it when nvcc is found AND
# nvidia-smi lists a GPU (so a machine with the toolkit but no GPU, like a CI runner or a laptop,
# keeps the plain CPU build and its build time); ON requires nvcc (not a GPU: it cross-compiles);
# OFF never builds it. Code for sm_90 (H100) plus compute_90 PTX, which newer GPUs JIT-compile;
# override with -DCMAKE_CUDA_ARCHITECTURES.
set(SEGFLOW_CUDA AUTO CACHE STRING "DEM CUDA backend: AUTO (nvcc and a GPU present), ON, OFF")
set_property(CACHE SEGFLOW_CUDA PROPERTY STRINGS AUTO ON OFF)
set(SEGFLOW_HAVE_CUDA OFF)
include(CheckLanguage)
if(NOT SEGFLOW_CUDA STREQUAL "OFF")
  check_language(CUDA)
  set(_segflow_gpu_seen OFF)
  if(CMAKE_CUDA_COMPILER AND SEGFLOW_CUDA STREQUAL "AUTO")
    find_program(SEGFLOW_NVIDIA_SMI nvidia-smi)
    if(SEGFLOW_NVIDIA_SMI)
      execute_process(COMMAND ${SEGFLOW_NVIDIA_SMI} -L OUTPUT_VARIABLE _segflow_gpus RESULT_VARIABLE _segflow_smi_rc
                      ERROR_QUIET TIMEOUT 20)
      if(_segflow_smi_rc EQUAL 0 AND _segflow_gpus MATCHES "GPU [0-9]")
        set(_segflow_gpu_seen ON)
      endif()
    endif()
  endif()
  if(CMAKE_CUDA_COMPILER AND (SEGFLOW_CUDA STREQUAL "ON" OR _segflow_gpu_seen))
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)  # "90" = sm_90 machine code + compute_90 PTX
    endif()
    set(CMAKE_CUDA_STANDARD 17)
    set(CMAKE_CUDA_STANDARD_REQUIRED ON)
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(SEGFLOW_HAVE_CUDA ON)
    message(STATUS "segflow: DEM CUDA backend ON (${CMAKE_CUDA_COMPILER}, architectures ${CMAKE_CUDA_ARCHITECTURES})")
  elseif(SEGFLOW_CUDA STREQUAL "ON")
    message(FATAL_ERROR "segflow: SEGFLOW_CUDA=ON but no CUDA compiler was found (set CMAKE_CUDA_COMPILER, e.g. /usr/local/cuda/bin/nvcc)")
  elseif(CMAKE_CUDA_COMPILER)
    message(STATUS "segflow: DEM CUDA backend OFF: nvcc found but no GPU listed by nvidia-smi (-DSEGFLOW_CUDA=ON builds it anyway)")
  else()
    message(STATUS "segflow: DEM CUDA backend OFF: no CUDA compiler")
  endif()
else()
  message(STATUS "segflow: DEM CUDA backend OFF (SEGFLOW_CUDA=OFF)")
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
add_subdirectory(calibrate)
add_subdirectory(validate)
add_subdirectory(report)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
