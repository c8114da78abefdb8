# Pipeline-wide sources (grow.cpp) are added here.
target_sources(ramus_core PRIVATE pipeline.cpp)
