add_executable(stfx main.cpp cli_common.cpp cli_docs.cpp cmd_info.cpp cmd_planes.cpp cmd_render.cpp cmd_render_object.cpp object_surface.cpp cmd_run.cpp cmd_backends.cpp cmd_config.cpp cmd_view.cpp cmd_preview.cpp preview_seeds.cpp cmd_devices.cpp cmd_segment.cpp clip_renderers.cpp)
target_link_libraries(stfx PRIVATE stfx_segment stfx_surfaces stfx_service stfx_presenters stfx_backends stfx_live stfx_control stfx_capture stfx_presence stfx_osc stfx_io stfx_core CLI11::CLI11
                           spdlog::spdlog OpenCV::imgproc)
stfx_warnings(stfx)

# cmake --install BUILD --prefix /usr/local (docs/installation.md): the CLI,
# the systemd unit, the example pieces and the installation guide.
# The man page and the bash completion come from the CLI definitions
# (stfx --man-page, stfx --bash-completion), made after each build of stfx.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/stfx.1 ${CMAKE_CURRENT_BINARY_DIR}/stfx.bash
                   COMMAND stfx --man-page > ${CMAKE_CURRENT_BINARY_DIR}/stfx.1
                   COMMAND stfx --bash-completion > ${CMAKE_CURRENT_BINARY_DIR}/stfx.bash
                   DEPENDS stfx VERBATIM)
add_custom_target(stfx_manual ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/stfx.1 ${CMAKE_CURRENT_BINARY_DIR}/stfx.bash)

install(TARGETS stfx RUNTIME DESTINATION bin)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/stfx.1 DESTINATION share/man/man1)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/stfx.bash DESTINATION share/bash-completion/completions RENAME stfx)
# The unit runs the binary where the install's prefix (also cmake --install
# --prefix) puts it; DESTDIR is honoured by file(INSTALL).
install(CODE "
  file(READ \"${PROJECT_SOURCE_DIR}/config/systemd/stfx.service\" unit)
  string(REPLACE \"/usr/local/bin/stfx\" \"\${CMAKE_INSTALL_PREFIX}/bin/stfx\" unit \"\${unit}\")
  file(WRITE \"${CMAKE_CURRENT_BINARY_DIR}/unit/stfx.service\" \"\${unit}\")
  file(INSTALL \"${CMAKE_CURRENT_BINARY_DIR}/unit/stfx.service\" DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
  file(INSTALL \"${CMAKE_CURRENT_BINARY_DIR}/unit/stfx.service\" DESTINATION \"\${CMAKE_INSTALL_PREFIX}/share/stfx/systemd\")
")
install(FILES ${PROJECT_SOURCE_DIR}/config/liquid-time.toml ${PROJECT_SOURCE_DIR}/config/slit-scan.toml
              ${PROJECT_SOURCE_DIR}/config/visitors.toml
              ${PROJECT_SOURCE_DIR}/config/elastic-screen.toml
              ${PROJECT_SOURCE_DIR}/config/thesis-effects.toml DESTINATION share/stfx/pieces)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/effects DESTINATION share/stfx/pieces)
install(FILES ${PROJECT_SOURCE_DIR}/docs/installation.md ${PROJECT_SOURCE_DIR}/docs/config.md
              ${PROJECT_SOURCE_DIR}/docs/formats.md ${PROJECT_SOURCE_DIR}/docs/effects.md ${PROJECT_SOURCE_DIR}/docs/osc.md
              ${PROJECT_SOURCE_DIR}/docs/segmentation.md
              DESTINATION share/doc/stfx)
