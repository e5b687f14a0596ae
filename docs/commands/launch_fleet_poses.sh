ros2 launch wpfcbf_ros case_study.launch.py controllers:=fleet pose_source:=fleet_poses num_robots:=3 shutdown_on_converged:=true
