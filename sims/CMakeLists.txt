vergence_module(sims
  SOURCES simulated_tracker.cpp scenes/demo_scenes.cpp scenes/helicopter.cpp scenes/landscape.cpp
  MODULES base stereo devices runtime interaction)
