ros2 topic echo /diagnostics diagnostic_msgs/msg/DiagnosticArray
