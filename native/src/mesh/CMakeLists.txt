# Sources of this stage are added here.
target_sources(ramus_core PRIVATE
  direct.cpp
  quality.cpp
  collisions.cpp
  writers.cpp
)
target_sources(ramus_core PRIVATE knot_build.cpp knot_check.cpp knot_hull.cpp knot_remesh.cpp
  knot_sweep.cpp)
