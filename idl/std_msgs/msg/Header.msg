# When and in which frame the data of a message was taken (ROS 2's std_msgs/Header).
builtin_interfaces/Time stamp
string frame_id
