#!/usr/bin/env python3
"""A stand-in ROS 2 detector: publishes vision_msgs/Detection2DArray on
/uav1/detections_2d at 30 Hz with rclcpp's sensor-data QoS, one "ugv" box
circling the image centre. Replace it with your detector node.
Needs ROS 2 (rclpy) and ros-$ROS_DISTRO-vision-msgs."""
import math

import rclpy
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from vision_msgs.msg import Detection2D, Detection2DArray, ObjectHypothesisWithPose


class Detector(Node):
    def __init__(self):
        super().__init__("detector")
        self.pub = self.create_publisher(Detection2DArray, "/uav1/detections_2d", qos_profile_sensor_data)
        self.t = 0
        self.create_timer(1.0 / 30.0, self.tick)

    def tick(self):
        msg = Detection2DArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = "uav1/camera"
        d = Detection2D()
        d.header = msg.header
        hyp = ObjectHypothesisWithPose()
        hyp.hypothesis.class_id = "ugv"
        hyp.hypothesis.score = 0.9
        d.results.append(hyp)
        d.bbox.center.position.x = 320.0 + 120.0 * math.cos(self.t / 60.0)
        d.bbox.center.position.y = 320.0 + 120.0 * math.sin(self.t / 60.0)
        d.bbox.size_x, d.bbox.size_y = 90.0, 60.0
        msg.detections.append(d)
        self.pub.publish(msg)
        self.t += 1


def main():
    rclpy.init()
    rclpy.spin(Detector())


if __name__ == "__main__":
    main()
