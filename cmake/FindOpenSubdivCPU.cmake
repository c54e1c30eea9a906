# Finds OpenSubdiv's CPU library and defines the imported target OpenSubdiv::osdCPU.
#
# Debian 12's libosd-dev ships an OpenSubdivConfig.cmake whose targets file
# also lists static archives the package does not contain, so
# find_package(OpenSubdiv CONFIG) fails hard. We read the version from the
# headers and import the shared library directly.
find_path(OpenSubdivCPU_INCLUDE_DIR opensubdiv/far/topologyRefiner.h)
find_library(OpenSubdivCPU_LIBRARY NAMES osdCPU)
if(OpenSubdivCPU_INCLUDE_DIR AND EXISTS ${OpenSubdivCPU_INCLUDE_DIR}/opensubdiv/version.h)
  file(STRINGS ${OpenSubdivCPU_INCLUDE_DIR}/opensubdiv/version.h _osd_version
       REGEX "#define OPENSUBDIV_VERSION v[0-9_]+")
  string(REGEX REPLACE ".*v([0-9]+)_([0-9]+)_([0-9]+).*" "\\1.\\2.\\3" OpenSubdivCPU_VERSION "${_osd_version}")
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenSubdivCPU
  REQUIRED_VARS OpenSubdivCPU_LIBRARY OpenSubdivCPU_INCLUDE_DIR
  VERSION_VAR OpenSubdivCPU_VERSION)
if(OpenSubdivCPU_FOUND AND NOT TARGET OpenSubdiv::osdCPU)
  add_library(OpenSubdiv::osdCPU SHARED IMPORTED)
  set_target_properties(OpenSubdiv::osdCPU PROPERTIES
    IMPORTED_LOCATION ${OpenSubdivCPU_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${OpenSubdivCPU_INCLUDE_DIR})
endif()
