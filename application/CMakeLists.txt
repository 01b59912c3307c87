# The application API (application.h, standard_controls.h: public) and the run every program
# gets from it: the run's flags, devices, pointers, display, record and replay.
vergence_module(application
  SOURCES run_main.cpp run_flags.cpp run.cpp run_context.cpp app_client.cpp record_replay.cpp standard_controls.cpp
          device_outputs.cpp pointers.cpp run_audio.cpp run_devices.cpp options.cpp cli_flags.cpp output_dir.cpp
          stats_report.cpp expected.cpp xr_run.cpp xr_frames.cpp push_feeds.cpp net_devices.cpp display_file.cpp
          cluster_frame.cpp cluster_run.cpp
  MODULES base stereo devices runtime interaction sims/devices
  LIBS nlohmann_json::nlohmann_json CLI11::CLI11
  PUBLIC_HEADERS application.h standard_controls.h)
