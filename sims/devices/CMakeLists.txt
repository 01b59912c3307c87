# Simulated devices: trackers, controllers, HID/USB/CAN peers (uhid, gadgetfs, vcan) and the
# simulated sources behind the device layer. Needs devices/ only: no GL, Bullet or OpenAL.
vergence_module(sims/devices
  SOURCES simulated_tracker.cpp tracker_stream.cpp simulated_source.cpp simulated_hid.cpp
          simulated_controller.cpp simulated_can_bus.cpp simulated_usb.cpp
          usb_gadget.cpp hid_gadget_peer.cpp uhid_device.cpp xbox360_peer.cpp
  MODULES base devices
  # No public header includes these; the library is installed for vergence_application,
  # which links it.
  INSTALLED)
