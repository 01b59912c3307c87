vergence_module(runtime
  SOURCES
    frame_loop.cpp frame_stats.cpp
    scene/bounds.cpp scene/mesh.cpp scene/shapes.cpp scene/node.cpp scene/scene.cpp
    scene/depth_range.cpp
    animation/alpha.cpp animation/interpolators.cpp
    dynamic/skinning.cpp dynamic/morph.cpp gltf/gltf_model.cpp gltf/gltf_json_check.cpp gltf/gltf_pose.cpp
    gltf/gltf_scene.cpp
    render/egl_context.cpp render/glfw_window.cpp render/gl_program.cpp
    render/render_target.cpp render/renderer.cpp render/scene_shader.cpp render/compositor.cpp render/image.cpp
    display/stereo_output.cpp display/headless_display.cpp display/window_display.cpp display/xr_display.cpp
    display/multi_screen_display.cpp cluster/cluster.cpp
    effects/particles.cpp effects/particle_effect.cpp effects/lod.cpp effects/billboard.cpp effects/text.cpp
    audio/spatial_sound.cpp
    xr/xr_common.cpp xr/xr_system.cpp xr/xr_session.cpp xr/xr_actions.cpp
  MODULES base stereo
  LIBS glm::glm PkgConfig::EPOXY
  PRIVATE_LIBS Freetype::Freetype PkgConfig::OPENAL PkgConfig::EGL PkgConfig::GLFW PkgConfig::X11 PNG::PNG PkgConfig::XXHASH TinyGLTF::TinyGLTF
               nlohmann_json::nlohmann_json OpenXR::openxr_loader PkgConfig::MPI
  PUBLIC_HEADERS
    view_platform.h
    scene/behavior.h scene/bounds.h scene/depth_range.h scene/mesh.h scene/node.h scene/scene.h scene/shapes.h
    animation/alpha.h animation/interpolators.h audio/spatial_sound.h dynamic/morph.h dynamic/skinning.h
    effects/billboard.h effects/lod.h effects/particle_effect.h effects/particles.h effects/text.h
    gltf/gltf_model.h gltf/gltf_scene.h)
