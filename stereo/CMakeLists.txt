vergence_module(stereo
  SOURCES frustum.cpp rig.cpp parallax.cpp output_mode.cpp
  LIBS glm::glm
  PUBLIC_HEADERS frustum.h output_mode.h parallax.h rig.h)
