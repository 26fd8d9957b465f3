# The installable library and the install rules (cmake --install BUILD --prefix P,
# or make install PREFIX=P): the commands, libfragsed.so (SONAME libfragsed.so.0)
# and libfragsed.a made from the objects of fragsed_core, include/fragsed.h,
# the pkg-config file fragsed.pc and the CMake package fragsed
# (find_package(fragsed) gives fragsed::fragsed, the shared library, and
# fragsed::fragsed_static).  Included from the top CMakeLists after every
# directory has added its sources to fragsed_core.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The shared library: hidden visibility in the objects, so that it exports
# exactly the FS_API functions; its own dependencies stay private.
add_library(fragsed_shared SHARED $<TARGET_OBJECTS:fragsed_core>)
target_link_libraries(fragsed_shared PRIVATE fragsed_core)
set_target_properties(fragsed_shared PROPERTIES
  OUTPUT_NAME fragsed EXPORT_NAME fragsed
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(NOT FS_SANITIZE AND NOT FS_FUZZ)
  # every symbol resolved at link time (clang's sanitizer runtimes are not
  # linked into shared libraries, so not in those builds)
  target_link_options(fragsed_shared PRIVATE -Wl,--no-undefined)
endif()
target_include_directories(fragsed_shared INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
add_library(fragsed::fragsed ALIAS fragsed_shared)

# The static library: the same objects; a program that links it also links
# what the core links (zlib, libm, and GSL, libpng, OpenMP when built with them).
set(FS_STATIC_DEPS ZLIB::ZLIB m)
set(FS_PC_PRIVATE "-lz -lm")
set(FS_PC_REQUIRES_PRIVATE "zlib")
if(FS_HAVE_ANALYSIS)
  find_package(GSL REQUIRED)  # imported targets are local to src/analysis
  find_package(PNG REQUIRED)
  list(APPEND FS_STATIC_DEPS GSL::gsl PNG::PNG)
  string(APPEND FS_PC_REQUIRES_PRIVATE " gsl libpng")
endif()
if(OpenMP_C_FOUND)
  list(APPEND FS_STATIC_DEPS OpenMP::OpenMP_C)
  string(APPEND FS_PC_PRIVATE " ${OpenMP_C_FLAGS}")
endif()
add_library(fragsed_static STATIC $<TARGET_OBJECTS:fragsed_core>)
target_link_libraries(fragsed_static INTERFACE ${FS_STATIC_DEPS})
set_target_properties(fragsed_static PROPERTIES
  OUTPUT_NAME fragsed EXPORT_NAME fragsed_static
  ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(fragsed_static INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

set(FS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fragsed)
install(TARGETS fragsed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET fragsed-mpi)
  install(TARGETS fragsed-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS fragsed_shared EXPORT fragsedTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS fragsed_static EXPORT fragsedStaticTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/fragsed.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT fragsedTargets NAMESPACE fragsed:: DESTINATION ${FS_CMAKE_DIR})
install(EXPORT fragsedStaticTargets NAMESPACE fragsed:: DESTINATION ${FS_CMAKE_DIR})

# The CMake package: relocatable (paths relative to the installed file).
set(FS_CONFIG_HAVE_ANALYSIS ${FS_HAVE_ANALYSIS})
set(FS_CONFIG_HAVE_OPENMP ${OpenMP_C_FOUND})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fragsedConfig.cmake.in
  ${PROJECT_BINARY_DIR}/fragsedConfig.cmake INSTALL_DESTINATION ${FS_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fragsedConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fragsedConfig.cmake
              ${PROJECT_BINARY_DIR}/fragsedConfigVersion.cmake
        DESTINATION ${FS_CMAKE_DIR})

# pkg-config: relocatable too (${pcfiledir}), so --prefix at install time holds.
file(RELATIVE_PATH FS_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" FS_PC_TO_PREFIX "${FS_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/fragsed.pc.in ${PROJECT_BINARY_DIR}/fragsed.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/fragsed.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
