# FindSuiteSparse: imported targets for the SuiteSparse components flapfsi uses.
#
#   find_package(SuiteSparse REQUIRED COMPONENTS UMFPACK CHOLMOD KLU)
#
# Produces SuiteSparse::SuiteSparseConfig, SuiteSparse::AMD and
# SuiteSparse::<COMPONENT> for each requested component, SuiteSparse_VERSION
# and SuiteSparse_<COMPONENT>_FOUND. SuiteSparse >= 7 ships its own CMake
# configs (SuiteSparse::UMFPACK, ...); they are used when present. Debian 12's
# SuiteSparse 5.12 ships none, so headers and libraries are searched for here.
# Hints: SuiteSparse_ROOT (CMake >= 3.12 honours it) or SUITESPARSE_ROOT.

include(FindPackageHandleStandardArgs)

set(_ss_hints ${SUITESPARSE_ROOT} $ENV{SUITESPARSE_ROOT})

function(_flapfsi_ss_library target libname header)
  if(TARGET SuiteSparse::${target})
    return()
  endif()
  find_path(SuiteSparse_${target}_INCLUDE_DIR ${header}
    HINTS ${_ss_hints} PATH_SUFFIXES include/suitesparse suitesparse include)
  find_library(SuiteSparse_${target}_LIBRARY ${libname}
    HINTS ${_ss_hints} PATH_SUFFIXES lib lib64)
  mark_as_advanced(SuiteSparse_${target}_INCLUDE_DIR SuiteSparse_${target}_LIBRARY)
  if(SuiteSparse_${target}_INCLUDE_DIR AND SuiteSparse_${target}_LIBRARY)
    add_library(SuiteSparse::${target} UNKNOWN IMPORTED)
    set_target_properties(SuiteSparse::${target} PROPERTIES
      IMPORTED_LOCATION "${SuiteSparse_${target}_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_${target}_INCLUDE_DIR}")
    set(SuiteSparse_${target}_FOUND TRUE PARENT_SCOPE)
  else()
    set(SuiteSparse_${target}_FOUND FALSE PARENT_SCOPE)
  endif()
endfunction()

# SuiteSparse 7+: prefer the upstream configs.
foreach(_comp IN LISTS SuiteSparse_FIND_COMPONENTS)
  if(NOT TARGET SuiteSparse::${_comp})
    find_package(${_comp} CONFIG QUIET HINTS ${_ss_hints})
  endif()
  if(TARGET SuiteSparse::${_comp})
    set(SuiteSparse_${_comp}_FOUND TRUE)
  endif()
endforeach()

if(NOT TARGET SuiteSparse::SuiteSparseConfig)
  find_package(SuiteSparse_config CONFIG QUIET HINTS ${_ss_hints})
endif()
_flapfsi_ss_library(SuiteSparseConfig suitesparseconfig SuiteSparse_config.h)
_flapfsi_ss_library(AMD amd amd.h)

set(_ss_header_UMFPACK umfpack.h)
set(_ss_header_CHOLMOD cholmod.h)
set(_ss_header_KLU klu.h)
set(_ss_header_SPQR SuiteSparseQR.hpp)
set(_ss_lib_UMFPACK umfpack)
set(_ss_lib_CHOLMOD cholmod)
set(_ss_lib_KLU klu)
set(_ss_lib_SPQR spqr)
foreach(_comp IN LISTS SuiteSparse_FIND_COMPONENTS)
  if(NOT DEFINED _ss_lib_${_comp})
    message(FATAL_ERROR "FindSuiteSparse: unknown component '${_comp}'; known: UMFPACK CHOLMOD KLU SPQR")
  endif()
  _flapfsi_ss_library(${_comp} ${_ss_lib_${_comp}} ${_ss_header_${_comp}})
  if(TARGET SuiteSparse::${_comp})
    set(SuiteSparse_${_comp}_FOUND TRUE)
    if(TARGET SuiteSparse::SuiteSparseConfig)
      get_target_property(_imp SuiteSparse::${_comp} IMPORTED)
      get_target_property(_iface SuiteSparse::${_comp} INTERFACE_LINK_LIBRARIES)
      if(_imp AND NOT _iface)
        set_property(TARGET SuiteSparse::${_comp} APPEND PROPERTY
          INTERFACE_LINK_LIBRARIES SuiteSparse::SuiteSparseConfig)
      endif()
    endif()
  endif()
endforeach()

# Version from SuiteSparse_config.h.
if(SuiteSparse_SuiteSparseConfig_INCLUDE_DIR AND
   EXISTS "${SuiteSparse_SuiteSparseConfig_INCLUDE_DIR}/SuiteSparse_config.h")
  file(STRINGS "${SuiteSparse_SuiteSparseConfig_INCLUDE_DIR}/SuiteSparse_config.h" _ss_ver
    REGEX "#define SUITESPARSE_(MAIN|SUB|SUBSUB)_VERSION[ \t]+[0-9]+")
  string(REGEX REPLACE ".*MAIN_VERSION[ \t]+([0-9]+).*" "\\1" _ss_major "${_ss_ver}")
  string(REGEX REPLACE ".*SUB_VERSION[ \t]+([0-9]+).*SUBSUB.*" "\\1" _ss_minor "${_ss_ver}")
  string(REGEX REPLACE ".*SUBSUB_VERSION[ \t]+([0-9]+).*" "\\1" _ss_patch "${_ss_ver}")
  set(SuiteSparse_VERSION "${_ss_major}.${_ss_minor}.${_ss_patch}")
endif()

if(NOT SuiteSparse_VERSION AND SuiteSparse_config_VERSION)
  set(SuiteSparse_VERSION ${SuiteSparse_config_VERSION})
endif()
if(TARGET SuiteSparse::SuiteSparseConfig)
  set(SuiteSparse_CONFIG_TARGET SuiteSparse::SuiteSparseConfig)
endif()
find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_CONFIG_TARGET
  VERSION_VAR SuiteSparse_VERSION
  HANDLE_COMPONENTS
  REASON_FAILURE_MESSAGE "install Debian's libsuitesparse-dev (scripts/bootstrap does) or set SuiteSparse_ROOT")
