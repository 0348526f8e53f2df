add_executable(stfx main.cpp cli_common.cpp cmd_info.cpp cmd_planes.cpp cmd_render.cpp cmd_run.cpp cmd_backends.cpp cmd_config.cpp cmd_view.cpp cmd_preview.cpp cmd_devices.cpp)
target_link_libraries(stfx PRIVATE stfx_service stfx_presenters stfx_backends stfx_live stfx_control stfx_capture stfx_presence stfx_osc stfx_io stfx_core CLI11::CLI11
                           spdlog::spdlog)
stfx_warnings(stfx)

# cmake --install BUILD --prefix /usr/local (docs/installation.md): the CLI,
# the systemd unit, the example pieces and the installation guide.
install(TARGETS stfx RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/config/systemd/stfx.service DESTINATION share/stfx/systemd)
install(FILES ${PROJECT_SOURCE_DIR}/config/liquid-time.toml ${PROJECT_SOURCE_DIR}/config/slit-scan.toml
              ${PROJECT_SOURCE_DIR}/config/thesis-effects.toml DESTINATION share/stfx/pieces)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/effects DESTINATION share/stfx/pieces)
install(FILES ${PROJECT_SOURCE_DIR}/docs/installation.md ${PROJECT_SOURCE_DIR}/docs/config.md DESTINATION share/doc/stfx)
