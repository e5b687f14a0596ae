ros2 launch wpfcbf_ros case_study.launch.py fleet:="$(ros2 pkg prefix --share wpfcbf_ros)/config/fleets/case_study.yaml" num_robots:=3 shutdown_on_converged:=true
