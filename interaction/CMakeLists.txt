# Picking (Bullet's collision world mirroring the scene); collision events; pick behaviours.
vergence_module(interaction
  SOURCES pick_world.cpp collision_world.cpp pick_rays.cpp pick_behaviors.cpp
  MODULES stereo runtime
  PRIVATE_LIBS PkgConfig::BULLET
  PUBLIC_HEADERS collision_world.h pick_behaviors.h pick_rays.h pick_world.h)
