# The demo scenes: the textbook's examples built on the runtime and interaction modules.
vergence_module(sims/scenes
  SOURCES demo_scenes.cpp helicopter.cpp landscape.cpp dynamic_surfaces.cpp interaction_scenes.cpp
          effects_scenes.cpp scene_sounds.cpp
  MODULES base runtime interaction)
