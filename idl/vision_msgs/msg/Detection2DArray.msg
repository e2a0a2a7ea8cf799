# The detections of one image (vision_msgs 4.x, as in ROS 2 Humble and Jazzy).
std_msgs/Header header
Detection2D[] detections
