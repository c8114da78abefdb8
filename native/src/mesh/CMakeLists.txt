# Sources of this stage are added here.
target_sources(ramus_core PRIVATE
  direct.cpp
  quality.cpp
  collisions.cpp
  writers.cpp
)
