# gilnav configuration: every key the modules read, with its default and unit.
# Unknown keys are errors (they name the key and the line). Override any key on the command line with
# --set section.key=value (the command line wins). `gilnav config --config FILE` prints the effective
# configuration with every default filled in.

output:
  # Trajectory files written next to trajectory.csv (which is always written): tum, kitti.
  trajectory_formats: [tum]

eval:
  time_tolerance_s: 0.005        # [s] |t_est - t_truth| for two epochs to be associated (no interpolation)
  skip_s: 0                      # [s] after the window start, left out of the accuracy figures
  convergence_thresholds_m: [0.2, 0.1]   # [m] horizontal-error thresholds for the convergence times
