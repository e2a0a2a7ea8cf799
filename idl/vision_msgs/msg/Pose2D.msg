# A position in the image plane [px] and a rotation [rad].
vision_msgs/Point2D position
float64 theta
