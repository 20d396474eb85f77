# Spatial calibration (DESIGN 4).
target_sources(metrack_core PRIVATE metrics.cpp)
