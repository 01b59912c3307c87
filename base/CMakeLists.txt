# base/version.h is generated from version.h.in (the project() version) into the build tree.
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/base/version.h @ONLY)
vergence_module(base SOURCES clock.cpp input_file.cpp text_lines.cpp json_nesting.cpp output_file.cpp stop_request.cpp LIBS Threads::Threads
  PUBLIC_HEADERS clock.h output_file.h result.h time.h version.h)
target_include_directories(vergence_base PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
