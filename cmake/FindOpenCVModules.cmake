# Finds the OpenCV modules stfx uses from Debian's per-module packages
# (libopencv-core-dev, -imgproc-dev, -video-dev, -features2d-dev,
# -calib3d-dev). Their CMake config files
# ship only with the libopencv-dev meta-package, which pulls in every module
# (contrib, dnn, Qt): this module keeps the install small.
# Defines OpenCV::core, OpenCV::imgproc, OpenCV::video, OpenCV::features2d,
# OpenCV::calib3d.
find_path(OpenCVModules_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_stfx_opencv_vars OpenCVModules_INCLUDE_DIR)
foreach(module core imgproc video features2d calib3d)
  find_library(OpenCVModules_${module}_LIBRARY NAMES opencv_${module})
  list(APPEND _stfx_opencv_vars OpenCVModules_${module}_LIBRARY)
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules REQUIRED_VARS ${_stfx_opencv_vars})
if(OpenCVModules_FOUND)
  foreach(module core imgproc video features2d calib3d)
    if(NOT TARGET OpenCV::${module})
      add_library(OpenCV::${module} UNKNOWN IMPORTED)
      set_target_properties(OpenCV::${module} PROPERTIES
        IMPORTED_LOCATION "${OpenCVModules_${module}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCVModules_INCLUDE_DIR}")
    endif()
  endforeach()
  set_property(TARGET OpenCV::imgproc APPEND PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::core)
  set_property(TARGET OpenCV::video APPEND PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::imgproc)
  set_property(TARGET OpenCV::features2d APPEND PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::imgproc)
  set_property(TARGET OpenCV::calib3d APPEND PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::features2d)
endif()
