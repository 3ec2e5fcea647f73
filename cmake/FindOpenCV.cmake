# Finds OpenCV 4 from Debian's per-component -dev packages.
#
# Why a find module: Debian ships OpenCVConfig.cmake only in the libopencv-dev metapackage, which
# pulls 41 more packages (~330 MB: contrib, dnn, video, …) that Roost never links. The component
# packages (libopencv-{core,imgproc,calib3d,imgcodecs}-dev) carry the headers and .so links we need.
#
# Produces imported targets opencv_<component> and OpenCV_LIBS / OpenCV_INCLUDE_DIRS.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(OpenCV_LIBS "")
set(_opencv_missing "")
foreach(_c IN LISTS OpenCV_FIND_COMPONENTS)
  find_library(OpenCV_${_c}_LIBRARY NAMES opencv_${_c})
  if(OpenCV_${_c}_LIBRARY AND OpenCV_INCLUDE_DIR)
    if(NOT TARGET opencv_${_c})
      add_library(opencv_${_c} UNKNOWN IMPORTED)
      set_target_properties(opencv_${_c} PROPERTIES
        IMPORTED_LOCATION "${OpenCV_${_c}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIR}")
    endif()
    list(APPEND OpenCV_LIBS opencv_${_c})
    set(OpenCV_${_c}_FOUND TRUE)
  else()
    list(APPEND _opencv_missing ${_c})
  endif()
endforeach()
set(OpenCV_INCLUDE_DIRS "${OpenCV_INCLUDE_DIR}")
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCV REQUIRED_VARS OpenCV_INCLUDE_DIR HANDLE_COMPONENTS
  REASON_FAILURE_MESSAGE "missing components: ${_opencv_missing} (run scripts/setup.sh)")
