vergence_module(base SOURCES clock.cpp LIBS Threads::Threads)
target_compile_definitions(vergence_base PUBLIC VERGENCE_VERSION="${PROJECT_VERSION}")
