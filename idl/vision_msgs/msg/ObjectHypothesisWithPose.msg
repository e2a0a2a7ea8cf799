# A class hypothesis with the object's pose.
ObjectHypothesis hypothesis
geometry_msgs/PoseWithCovariance pose
