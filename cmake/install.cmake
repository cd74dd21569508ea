# Install rules: headers, the three libraries (static unless BUILD_SHARED_LIBS), the motionkit
# executable, the CMake package motionkit (targets motionkit::analysis, ::datasets, ::report)
# and motionkit.pc. A consumer writes find_package(motionkit 0.1 REQUIRED) and links
# motionkit::analysis; README "Use motionkit from your own code".
include(CMakePackageConfigHelpers)

set(MOTIONKIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/motionkit)

install(TARGETS motionkit_analysis motionkit_datasets motionkit_report
  EXPORT motionkitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET motionkit)
  install(TARGETS motionkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
foreach(dir libanalysis datasets reports)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

install(EXPORT motionkitTargets NAMESPACE motionkit:: DESTINATION ${MOTIONKIT_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/motionkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/motionkitConfig.cmake INSTALL_DESTINATION ${MOTIONKIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/motionkitConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/motionkitConfig.cmake ${PROJECT_BINARY_DIR}/motionkitConfigVersion.cmake
  DESTINATION ${MOTIONKIT_CMAKE_DIR})

# pkg-config: a static library needs its private dependencies on the link line too.
set(MOTIONKIT_PC_LIBS_PRIVATE "")
foreach(lib ${HDF5_C_LIBRARIES})
  string(APPEND MOTIONKIT_PC_LIBS_PRIVATE " ${lib}")
endforeach()
# Ceres as the shared library, which brings its own dependencies (BLAS, LAPACK, SuiteSparse).
string(APPEND MOTIONKIT_PC_LIBS_PRIVATE " -lceres -lglog -lgflags -lpthread")
file(RELATIVE_PATH MOTIONKIT_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
configure_file(${PROJECT_SOURCE_DIR}/cmake/motionkit.pc.in ${PROJECT_BINARY_DIR}/motionkit.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/motionkit.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
