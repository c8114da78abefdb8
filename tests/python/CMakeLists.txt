# Plain-CPython tests of the extension module (stdlib unittest), with every interpreter at hand:
# the one the module was configured with and `python3` on PATH when that is another one.
if(NOT TARGET ramus_python)
  return()
endif()
set(ramus_pythons ${RAMUS_PYTHON_EXECUTABLE})
find_program(RAMUS_PATH_PYTHON3 NAMES python3 NO_CACHE)
if(RAMUS_PATH_PYTHON3)
  execute_process(COMMAND ${RAMUS_PATH_PYTHON3} -c "import sys; print(sys.version_info >= (3, 10))"
                  OUTPUT_VARIABLE path_python_ok OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  get_filename_component(a ${RAMUS_PATH_PYTHON3} REALPATH)
  get_filename_component(b ${RAMUS_PYTHON_EXECUTABLE} REALPATH)
  if(path_python_ok STREQUAL "True" AND NOT a STREQUAL b)
    list(APPEND ramus_pythons ${RAMUS_PATH_PYTHON3})
  endif()
endif()

set(i 0)
foreach(python IN LISTS ramus_pythons)
  set(name python_module)
  if(i GREATER 0)
    set(name python_module_path_python3)
  endif()
  add_test(NAME ${name}
           COMMAND ${python} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_*.py" -v)
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 ENVIRONMENT
    "RAMUS_PYTHON_DIR=$<TARGET_FILE_DIR:ramus_python>;RAMUS_MODULE_FILE=$<TARGET_FILE:ramus_python>;RAMUS_CXX=${CMAKE_CXX_COMPILER};RAMUS_PYTHON_INCLUDE=${RAMUS_PYTHON_INCLUDE_DIR};RAMUS_ADDON_SOURCE=${PROJECT_SOURCE_DIR}/addon;PYTHONDONTWRITEBYTECODE=1")
  math(EXPR i "${i} + 1")
endforeach()
