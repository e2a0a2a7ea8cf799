# A point in time: whole seconds plus nanoseconds (ROS 2's builtin_interfaces/Time).
int32 sec
uint32 nanosec
