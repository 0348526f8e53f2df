# stfx_core: the STV, geometry and sampling. No GL, no devices, no file formats.
add_library(stfx_core STATIC
  core/atomic_output.cpp
  core/memory_budget.cpp
  core/interrupt.cpp
  core/text_file.cpp
  stv/frame.cpp
  stv/volume.cpp
  stv/dmabuf_frame.cpp
  geometry/plane.cpp
  geometry/plane_file.cpp
  geometry/slicing.cpp
  geometry/surface.cpp
  geometry/spline_basis.cpp
  geometry/surface_grid.cpp
  geometry/spline_rows_hwy.cpp
  geometry/surface_path.cpp
  sampling/resampler.cpp
  sampling/surface_resampler.cpp
  sampling/surface_frames.cpp
  sampling/kernels_hwy.cpp
  sampling/kernels_hwy_cubic.cpp
  sampling/kernels_hwy_points.cpp
  sampling/colour.cpp
  sampling/frame_sampler.cpp
  render/renderer.cpp
  view/view.cpp
  view/surface_handles.cpp
  view/surface_editor.cpp
  segment/seeds.cpp
  segment/clean_plate.cpp
  segment/object_effect.cpp
)
target_include_directories(stfx_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_core PUBLIC glm::glm PRIVATE OpenMP::OpenMP_CXX PkgConfig::HWY)
# Every Highway target must round as the scalar kernels do (kernels_hwy.cpp),
# and resampler.cpp's generic float paths (border pixels, which the GLES
# shader mirrors) must round alike on every CPU: where FMA is baseline (arm)
# GCC would otherwise fuse their separate multiplies and adds.
set_source_files_properties(sampling/kernels_hwy.cpp sampling/kernels_hwy_cubic.cpp sampling/kernels_hwy_points.cpp sampling/resampler.cpp
                            sampling/surface_resampler.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# Surface points too: the same point on every CPU (arm would fuse the
# splines' multiply-adds), and the vectorised spline rows equal to the
# generic ones.
set_source_files_properties(geometry/surface.cpp geometry/spline_basis.cpp geometry/surface_grid.cpp geometry/spline_rows_hwy.cpp
                            geometry/surface_path.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
stfx_warnings(stfx_core)

# stfx_io: every frame format (OpenImageIO, FFmpeg, YUV files, raw volumes).
add_library(stfx_io STATIC
  io/format.cpp
  io/load.cpp
  io/image_sequence.cpp
  io/video.cpp
  io/video_probe.cpp
  io/ffmpeg_log.cpp
  io/animated_gif.cpp
  io/video_writer.cpp
  io/y4m.cpp
  io/yuv_files.cpp
  io/raw_volume.cpp
  io/binary_file.cpp
  io/map_image.cpp
)
target_include_directories(stfx_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_io PUBLIC stfx_core PRIVATE OpenImageIO::OpenImageIO PkgConfig::LIBAV)
stfx_warnings(stfx_io)

# stfx_live: the rolling STV in live mode, the effects and their animation,
# the pipeline that runs a piece. No GL, no devices.
add_library(stfx_live STATIC
  live/live_volume.cpp
  live/delay_sampler.cpp
  live/delay_kernels_hwy.cpp
  live/effect.cpp
  live/easing.cpp
  live/time_map.cpp
  live/liquid_time.cpp
  live/visitor_effect.cpp
  live/plane_effect.cpp
  live/surface_effect.cpp
)
target_include_directories(stfx_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_live PUBLIC stfx_core PRIVATE OpenMP::OpenMP_CXX PkgConfig::HWY)
stfx_warnings(stfx_live)

# stfx_toml: checked reading of TOML documents (the config, surface files),
# every problem one "FILE:LINE:COLUMN: key.path: problem" line.
add_library(stfx_toml STATIC core/toml_reader.cpp)
target_include_directories(stfx_toml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_toml PUBLIC stfx_core PkgConfig::TOMLPP)
stfx_warnings(stfx_toml)

# stfx_surfaces: surface files (TOML), their expressions and mesh files.
add_library(stfx_surfaces STATIC
  geometry/surface_file.cpp
  geometry/expression.cpp
  geometry/mesh_file.cpp
)
target_include_directories(stfx_surfaces PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_surfaces PUBLIC stfx_core PRIVATE stfx_io stfx_toml PkgConfig::MUPARSER assimp::assimp)
stfx_warnings(stfx_surfaces)

# stfx_control: the config (TOML schema, check, dump) and the controller
# (scenes, playlist, schedule).
add_library(stfx_control STATIC
  control/config_parse.cpp
  control/config_scene.cpp
  control/config_dump.cpp
)
target_include_directories(stfx_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_sources(stfx_control PRIVATE
  control/controller.cpp
  control/piece.cpp
  control/run_loop.cpp
  control/frame_pacer.cpp
  control/live_reload.cpp
  control/service_heartbeat.cpp
  control/status_line.cpp
  control/reloader.cpp
  control/status_board.cpp
  control/team_warmer.cpp
)
target_link_libraries(stfx_control PUBLIC stfx_live stfx_io stfx_core PRIVATE stfx_surfaces stfx_toml PkgConfig::TOMLPP OpenMP::OpenMP_CXX spdlog::spdlog)
stfx_warnings(stfx_control)

# stfx_segment: a chosen object's spatio-temporal object (OpenCV's
# morphology and connected components on the STV's frames), the camera's
# motion (ORB matches, RANSAC homographies) and the object effects' frames.
add_library(stfx_segment STATIC
  segment/camera_motion.cpp
  segment/frame_mats.cpp
  segment/local_plate.cpp
  segment/object_compositor.cpp
  segment/segment.cpp
)
target_include_directories(stfx_segment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_segment PUBLIC stfx_core PRIVATE OpenCV::calib3d OpenCV::video OpenMP::OpenMP_CXX)
stfx_warnings(stfx_segment)

# stfx_presence: where visitors are (scripted tracks, the OpenCV tracker).
add_library(stfx_presence STATIC
  presence/scripted_presence.cpp
  presence/tracker.cpp
)
target_include_directories(stfx_presence PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_presence PUBLIC stfx_core PRIVATE OpenCV::video)
stfx_warnings(stfx_presence)
