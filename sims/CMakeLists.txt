vergence_module(sims
  SOURCES simulated_tracker.cpp tracker_stream.cpp simulated_source.cpp simulated_hid.cpp
          simulated_controller.cpp simulated_can_bus.cpp simulated_usb.cpp
          usb_gadget.cpp hid_gadget_peer.cpp uhid_device.cpp xbox360_peer.cpp
          scenes/demo_scenes.cpp scenes/helicopter.cpp scenes/landscape.cpp scenes/dynamic_surfaces.cpp scenes/interaction_scenes.cpp scenes/effects_scenes.cpp scenes/scene_sounds.cpp
  MODULES base stereo devices runtime interaction)
