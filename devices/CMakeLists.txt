vergence_module(devices SOURCES pose.cpp MODULES base LIBS glm::glm)
