# FindIpopt: Ipopt through pkg-config (Debian: coinor-libipopt-dev).
# Defines the imported target Ipopt::Ipopt.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PC_IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Ipopt REQUIRED_VARS PC_IPOPT_FOUND VERSION_VAR PC_IPOPT_VERSION)
if(Ipopt_FOUND AND NOT TARGET Ipopt::Ipopt)
  add_library(Ipopt::Ipopt INTERFACE IMPORTED)
  target_link_libraries(Ipopt::Ipopt INTERFACE PkgConfig::PC_IPOPT)
endif()
