ros2 launch wpfcbf_ros case_study.launch.py sim:=false fleet:=my_robots.fleet.yaml
