vergence_module(devices
  SOURCES pose.cpp pose_history.cpp device.cpp device_identity.cpp gamepad.cpp device_clock.cpp hub.cpp pose_driver.cpp can_transport.cpp usb_transport.cpp can/dbc.cpp can/dbc_codec.cpp can/socketcan.cpp can/can_description.cpp can/can_device.cpp
          hid/report_descriptor.cpp hid/report_fields.cpp hid/report_decoder.cpp hid/usages.cpp
          hid/descriptor_text.cpp hid/descriptor_file.cpp hid/hidraw_node.cpp hid/hid_device.cpp hid/generic_driver.cpp hid/sony_driver.cpp
          hid/dk2_driver.cpp hid/hid_drivers.cpp hid/hidraw_source.cpp imu_filter.cpp
          usb/libusb_source.cpp usb/xbox360_driver.cpp
          net/clock_offset.cpp net/dtrack.cpp net/vrpn_wire.cpp net/vrpn_client.cpp
          record/hid_recorder.cpp record/tum.cpp record/candump.cpp
          record/usb_log.cpp record/json_fields.cpp record/session.cpp record/recorder.cpp replay/replay_source.cpp
          mirror/hub_delta.cpp mirror/hub_recorder.cpp mirror/mirror_source.cpp
  MODULES base
  LIBS glm::glm Threads::Threads
  PRIVATE_LIBS nlohmann_json::nlohmann_json PkgConfig::HIDAPI PkgConfig::UDEV PkgConfig::LIBUSB
  PUBLIC_HEADERS can_transport.h device.h gamepad.h hid_transport.h hub.h pose.h pose_history.h pose_stream.h
                 sample.h spsc_ring.h usb_transport.h)
