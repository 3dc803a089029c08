# io: scene files (schema + loader), atomic files, the HDF5 results layer, closure files, progress lines.
add_library(segflow_io atomic_file.cpp scene.cpp scene_schema.cpp scene_options.cpp h5.cpp closure_io.cpp drag_io.cpp xdmf.cpp progress.cpp closure_setup.cpp
            ${SEGFLOW_VERSION_CPP})
add_dependencies(segflow_io segflow_version_stamp)
target_include_directories(segflow_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(segflow_io PUBLIC segflow_closures hdf5::hdf5 PRIVATE tomlplusplus::tomlplusplus)
segflow_target_defaults(segflow_io)
