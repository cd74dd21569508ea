# The Python package `motionkit` (docs/python.md): the extension module _motionkit (pybind11)
# and the pure-Python layer beside it, assembled in <build>/python/motionkit/ (importable with
# PYTHONPATH=<build>/python) and installed into the prefix's Python package folder.

pybind11_add_module(motionkit_python MODULE
  src/module.cpp
  src/convert.cpp
  src/io.cpp
  src/analysis.cpp)
target_link_libraries(motionkit_python PRIVATE motionkit::analysis)
set_target_properties(motionkit_python PROPERTIES
  OUTPUT_NAME _motionkit
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/motionkit
  CXX_VISIBILITY_PRESET hidden)

set(MOTIONKIT_PYTHON_SOURCES __init__.py _tables.py)
foreach(file ${MOTIONKIT_PYTHON_SOURCES})
  configure_file(motionkit/${file} ${CMAKE_BINARY_DIR}/python/motionkit/${file} COPYONLY)
endforeach()

if(MOTIONKIT_INSTALL)
  # Python3_SITEARCH relative to the interpreter's prefix (Debian: lib/python3/dist-packages),
  # under CMAKE_INSTALL_PREFIX.
  if(NOT DEFINED MOTIONKIT_PYTHON_INSTALL_DIR)
    execute_process(
      COMMAND ${Python3_EXECUTABLE} -c "import sys, os, sysconfig; print(os.path.relpath(sysconfig.get_path('platlib'), sys.prefix))"
      OUTPUT_VARIABLE site OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(Python3_SITEARCH MATCHES "/dist-packages$")
      set(site "lib/python3/dist-packages")
    endif()
    set(MOTIONKIT_PYTHON_INSTALL_DIR "${site}" CACHE STRING "Where cmake --install puts the Python package, relative to the prefix")
  endif()
  install(TARGETS motionkit_python LIBRARY DESTINATION ${MOTIONKIT_PYTHON_INSTALL_DIR}/motionkit COMPONENT python)
  foreach(file ${MOTIONKIT_PYTHON_SOURCES})
    install(FILES motionkit/${file} DESTINATION ${MOTIONKIT_PYTHON_INSTALL_DIR}/motionkit COMPONENT python)
  endforeach()
endif()
