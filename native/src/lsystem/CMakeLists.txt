target_sources(ramus_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/word.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/error.cpp
)
