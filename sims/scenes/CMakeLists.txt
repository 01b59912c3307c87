# The demo scenes: the textbook's examples, each an application on the public API
# (application/application.h, demo_app.h).
vergence_module(sims/scenes
  SOURCES demo_scenes.cpp demo_app.cpp helicopter.cpp landscape.cpp dynamic_surfaces.cpp interaction_scenes.cpp
          effects_scenes.cpp scene_sounds.cpp
  MODULES base runtime interaction application)
