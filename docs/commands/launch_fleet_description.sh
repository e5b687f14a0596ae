ros2 launch wpfcbf_ros case_study.launch.py fleet:="$(ros2 pkg prefix --share wpfcbf_ros)/config/case_study.fleet.yaml" num_robots:=3 shutdown_on_converged:=true
