# The six robots of the case study (the paper's Section VI), as a fleet description.
# Use it with `ros2 launch wpfcbf_ros case_study.launch.py fleet:=FILE` or `wpfcbf ... --fleet FILE`;
# the parameters (barrier, actuators, gains) come from the parameter file, config/case_study.yaml.
# What this file gives wins over the parameter file. Format: docs/reference/fleet-description.md.
robots:
  - name: robot_1
    initial_pose: [0.78, -0.56, -1.54]    # x, y, theta (m, m, rad)
  - name: robot_2
    initial_pose: [0.83, 0.35, -0.35]
  - name: robot_3
    initial_pose: [0.28, 0.59, 0.03]
  - name: robot_4
    initial_pose: [-0.28, 0.59, 0.34]
  - name: robot_5
    initial_pose: [-0.83, 0.35, 3.11]
  - name: robot_6
    initial_pose: [-0.78, -0.56, 1.84]
