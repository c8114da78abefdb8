# Pipeline-wide sources (grow.cpp) are added here.
