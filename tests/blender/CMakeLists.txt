# In-Blender tests (stdlib unittest inside `blender -b`), run when Blender is installed. They
# install build/ramus-addon.zip into a scratch user folder, never the real one.
if(NOT TARGET ramus_addon)
  return()
endif()
find_program(RAMUS_BLENDER blender)
if(NOT RAMUS_BLENDER)
  message(STATUS "Blender not found: the in-Blender tests are not registered")
  return()
endif()

set(user ${CMAKE_CURRENT_BINARY_DIR}/user)
set(blender_env "BLENDER_USER_SCRIPTS=${user}/scripts;BLENDER_USER_CONFIG=${user}/config;PYTHONDONTWRITEBYTECODE=1")
add_test(NAME blender_scratch_user COMMAND ${CMAKE_COMMAND} -E rm -rf ${user})
set_tests_properties(blender_scratch_user PROPERTIES FIXTURES_SETUP blender_user)

add_test(NAME blender_addon
         COMMAND ${RAMUS_BLENDER} -b --factory-startup --python-exit-code 1
                 --python ${CMAKE_CURRENT_SOURCE_DIR}/test_addon.py -- ${PROJECT_BINARY_DIR}/ramus-addon.zip)
add_test(NAME blender_headless
         COMMAND ${RAMUS_BLENDER} -b --factory-startup --python-exit-code 1
                 --python ${CMAKE_CURRENT_SOURCE_DIR}/test_headless.py --
                 ${PROJECT_SOURCE_DIR}/scripts/grow_tree.py ${PROJECT_BINARY_DIR}/ramus-addon.zip
                 ${CMAKE_CURRENT_BINARY_DIR}/headless)
set_tests_properties(blender_addon blender_headless PROPERTIES
  ENVIRONMENT "${blender_env}" FIXTURES_REQUIRED blender_user TIMEOUT 600 RESOURCE_LOCK blender_user)
