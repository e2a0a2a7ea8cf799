# One detected object: class hypotheses and its box in the image.
std_msgs/Header header
ObjectHypothesisWithPose[] results
BoundingBox2D bbox
string id
