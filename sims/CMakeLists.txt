vergence_module(sims
  SOURCES simulated_tracker.cpp tracker_stream.cpp simulated_source.cpp simulated_hid.cpp
          simulated_controller.cpp simulated_can_bus.cpp simulated_usb.cpp
          scenes/demo_scenes.cpp scenes/helicopter.cpp scenes/landscape.cpp
  MODULES base stereo devices runtime interaction)
