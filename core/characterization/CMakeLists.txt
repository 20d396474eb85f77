# Sensor characterization (paper 2.2, docs/dev/architecture.md#characterization): stimulus, Welch
# spectra, sensor-model fit, and the characterization simulator.
target_sources(metrack_core PRIVATE
  stimulus.cpp
  sensor_fit.cpp
  characterize.cpp
  quality.cpp
  averaging.cpp
  workbench_view.cpp
  ../sim/characterization_sim.cpp
)
