# stfx_service: running as a service (systemd's notify protocol, journald
# logging with rate limiting, the technicians' status page). The runtime sees
# only control/service_notifier.h and control/status_board.h; libsystemd and
# libmicrohttpd (the status page's HTTP server) are linked here and nowhere else.
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(LIBMICROHTTPD REQUIRED IMPORTED_TARGET libmicrohttpd)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_library(stfx_service STATIC
  sd_notifier.cpp
  logging.cpp
  status_server.cpp
  stop_guard.cpp
)
target_include_directories(stfx_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stfx_service PUBLIC stfx_control stfx_core spdlog::spdlog PRIVATE PkgConfig::LIBSYSTEMD PkgConfig::LIBMICROHTTPD PkgConfig::TURBOJPEG Threads::Threads)
stfx_warnings(stfx_service)
