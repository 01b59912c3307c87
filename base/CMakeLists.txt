vergence_module(base SOURCES clock.cpp input_file.cpp text_lines.cpp json_nesting.cpp output_file.cpp stop_request.cpp LIBS Threads::Threads)
target_compile_definitions(vergence_base PUBLIC VERGENCE_VERSION="${PROJECT_VERSION}")
