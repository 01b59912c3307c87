vergence_module(devices
  SOURCES pose.cpp pose_history.cpp device.cpp device_clock.cpp hub.cpp pose_driver.cpp can/can_frame.cpp
          hid/report_descriptor.cpp hid/report_fields.cpp hid/usages.cpp hid/generic_driver.cpp
          record/text_lines.cpp record/hid_recorder.cpp record/tum.cpp record/candump.cpp
          record/usb_log.cpp record/session.cpp record/recorder.cpp replay/replay_source.cpp
  MODULES base
  LIBS glm::glm Threads::Threads
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
