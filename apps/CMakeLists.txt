add_subdirectory(stfx)
