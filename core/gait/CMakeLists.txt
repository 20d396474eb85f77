target_sources(metrack_core PRIVATE
  stride_events.cpp
  stride_edits.cpp
  gait_analysis.cpp
  knee_pairs.cpp
  normative_band.cpp
  knee_angles.cpp
)
