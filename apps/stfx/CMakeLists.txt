add_executable(stfx main.cpp cli_common.cpp cmd_info.cpp cmd_planes.cpp cmd_render.cpp cmd_run.cpp cmd_backends.cpp cmd_config.cpp cmd_view.cpp cmd_preview.cpp)
target_link_libraries(stfx PRIVATE stfx_presenters stfx_backends stfx_live stfx_control stfx_capture stfx_presence stfx_osc stfx_io stfx_core CLI11::CLI11
                           spdlog::spdlog)
stfx_warnings(stfx)
