target_sources(ramus_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/word.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/error.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/parser.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rewriter.cpp
)
