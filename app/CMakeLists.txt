# The vergence executable: the CLI over every module, the top of the DAG. The commands live in
# the library vergence_app, one file each (commands.h); main.cpp only dispatches. The demo
# command picks a demo scene (sims/scenes) and runs it as an application (application/).
vergence_module(app
  SOURCES demo_command.cpp record_command.cpp replay_command.cpp rig_command.cpp devices_command.cpp
          hid_decode_command.cpp can_decode_command.cpp skin_command.cpp pick_command.cpp xr_info_command.cpp
  MODULES base stereo devices runtime interaction sims/devices application sims/scenes
  LIBS nlohmann_json::nlohmann_json CLI11::CLI11)
add_executable(vergence main.cpp)
target_link_libraries(vergence PRIVATE vergence_app CLI11::CLI11 vergence_warnings)
set_target_properties(vergence PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS vergence RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
