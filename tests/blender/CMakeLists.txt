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

# The real UI under Xvfb (software OpenGL): grows a tree through the interactive Generate path
# and saves a screenshot of the sidebar (docs/images/ui-sidebar.png is a copy of it). The scratch
# user folder gets a userpref.blend with the splash off first, since the first-run splash would
# swallow the simulated clicks.
find_program(RAMUS_XVFB_RUN xvfb-run)
if(RAMUS_XVFB_RUN)
  set(ui_user ${CMAKE_CURRENT_BINARY_DIR}/ui-user)
  set(ui_env "BLENDER_USER_SCRIPTS=${ui_user}/scripts;BLENDER_USER_CONFIG=${ui_user}/config;PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME blender_ui_prefs
           COMMAND ${RAMUS_BLENDER} -b --factory-startup --python-exit-code 1 --python-expr
                   "import bpy; bpy.context.preferences.view.show_splash = False; bpy.ops.wm.save_userpref()")
  add_test(NAME blender_ui_screenshot
           COMMAND ${RAMUS_XVFB_RUN} -a -s "-screen 0 1600x1000x24"
                   ${RAMUS_BLENDER} --enable-event-simulate
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/ui_screenshot.py --
                   ${PROJECT_BINARY_DIR}/ramus-addon.zip ${CMAKE_CURRENT_BINARY_DIR}/ui-sidebar.png)
  set_tests_properties(blender_ui_prefs PROPERTIES ENVIRONMENT "${ui_env}" FIXTURES_SETUP blender_ui)
  set_tests_properties(blender_ui_screenshot PROPERTIES ENVIRONMENT "${ui_env};LIBGL_ALWAYS_SOFTWARE=1"
                       FIXTURES_REQUIRED blender_ui TIMEOUT 180 RESOURCE_LOCK blender_ui)
else()
  message(STATUS "xvfb-run not found: the UI screenshot test is not registered")
endif()
