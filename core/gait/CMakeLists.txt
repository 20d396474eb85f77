target_sources(metrack_core PRIVATE
  stride_events.cpp
  gait_analysis.cpp
  knee_pairs.cpp
  knee_angles.cpp
)
