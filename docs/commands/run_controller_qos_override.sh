ros2 run wpfcbf_ros controller --ros-args -r __ns:=/robot_1 \
  -p qos_overrides./robot_1/odom.subscription.reliability:=reliable
