ros2 run wpfcbf_ros controller_managed --ros-args -r __ns:=/robot_1 \
  --params-file "$(ros2 pkg prefix --share wpfcbf_ros)/config/robotarium.yaml" \
  -p robot_name:=robot_1 -p "neighbours:=[robot_2, robot_3]"
