ros2 launch wpfcbf_ros case_study.launch.py managed:=true shutdown_on_converged:=true
