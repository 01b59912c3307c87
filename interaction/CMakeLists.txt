# Picking (Bullet's collision world mirroring the scene); collisions and behaviours follow.
vergence_module(interaction
  SOURCES pick_world.cpp collision_world.cpp pick_rays.cpp
  MODULES base stereo devices runtime
  PRIVATE_LIBS PkgConfig::BULLET)
