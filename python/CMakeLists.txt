# The Python package (python/tubenet over libtubenet.so through ctypes): copied into build/python with a
# _config.py naming the library of the build tree (`PYTHONPATH=build/python python3 -c "import tubenet"`),
# installed into <prefix>/lib/python3/dist-packages with one naming the installed library.
if(NOT TARGET tubenet_shared)
  return()
endif()
file(GLOB TUBENET_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tubenet/*.py)
set(TUBENET_PY_BUILD ${CMAKE_BINARY_DIR}/python/tubenet)
file(GENERATE OUTPUT ${TUBENET_PY_BUILD}/_config.py
     CONTENT "# written by CMake: the shared library of this build tree\nLIBRARY = \"$<TARGET_FILE:tubenet_shared>\"\n")
add_custom_target(python_package ALL
                  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${TUBENET_PY_SOURCES} ${TUBENET_PY_BUILD}
                  DEPENDS ${TUBENET_PY_SOURCES} tubenet_shared COMMENT "Python package in ${TUBENET_PY_BUILD}")
# installed: <prefix>/lib/python3.X/dist-packages/tubenet, where Debian's python3 looks under /usr/local
# (make install), the library found from there (any --prefix)
set(TUBENET_PY_INSTALL_DIR lib/python3/dist-packages)
foreach(candidate /usr/bin/python3 python3)
  find_program(py_${candidate} NAMES ${candidate} NO_CACHE)
  if(py_${candidate})
    execute_process(COMMAND ${py_${candidate}} -c "import sys; print('lib/python%d.%d/dist-packages' % sys.version_info[:2])"
                    OUTPUT_VARIABLE dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE failed)
    if(NOT failed)
      set(TUBENET_PY_INSTALL_DIR ${dir})
      break()
    endif()
  endif()
endforeach()
set(TUBENET_PY_INSTALL_DIR ${TUBENET_PY_INSTALL_DIR} PARENT_SCOPE)
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/python-install/_config.py
     CONTENT "# written by CMake: the installed shared library, relative to this package\nimport os\n\nLIBRARY = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), \"..\", \"..\", \"..\", \"..\",\n                                       \"${CMAKE_INSTALL_LIBDIR}\", \"$<TARGET_SONAME_FILE_NAME:tubenet_shared>\"))\n")
install(FILES ${TUBENET_PY_SOURCES} ${CMAKE_BINARY_DIR}/python-install/_config.py DESTINATION ${TUBENET_PY_INSTALL_DIR}/tubenet)
message(STATUS "tubenet: the Python package installs into <prefix>/${TUBENET_PY_INSTALL_DIR}")
