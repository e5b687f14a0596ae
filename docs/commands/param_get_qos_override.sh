ros2 param get /robot_1/controller qos_overrides./robot_1/odom.subscription.reliability
