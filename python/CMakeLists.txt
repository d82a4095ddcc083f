# The `sceneglue` Python package: the compiled module (pybind11, built for
# Debian's /usr/bin/python3) plus the pure-Python files, laid out as a package
# in ${CMAKE_BINARY_DIR}/python/sceneglue (scripts/build.sh puts that folder on
# python3's path with a .pth file).
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the Python package is not built (scripts/setup.sh installs pybind11-dev)")
  return()
endif()
set(SG_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/sceneglue)
pybind11_add_module(_sceneglue module.cc)
target_link_libraries(_sceneglue PRIVATE sceneglue_pipelines)
sg_prefer_openblas(_sceneglue)
target_include_directories(_sceneglue PRIVATE ${PROJECT_BINARY_DIR}/generated)
set_target_properties(_sceneglue PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SG_PYTHON_PACKAGE_DIR})
foreach(file __init__.py hloc.py)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/sceneglue/${file} ${SG_PYTHON_PACKAGE_DIR}/${file} COPYONLY)
endforeach()
if(SCENEGLUE_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_tests PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SCENEGLUE_CLI=$<TARGET_FILE:sceneglue>;SCENEGLUE_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=2")
endif()
