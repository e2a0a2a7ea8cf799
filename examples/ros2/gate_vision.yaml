# A gate fed by a ROS 2 detector (vision_msgs/Detection2DArray on
# /uav1/detections_2d), publishing /uav1/heading_command and
# /uav1/gate_status. Run: confgate node --config examples/ros2/gate_vision.yaml
node:
  name: gate_uav1               # the ROS 2 node name (ros2 node list: /gate_uav1)
  domain: 0                     # = ROS_DOMAIN_ID
  transport: udp                # what ROS 2's middleware can reach
  ros_graph: {distro: jazzy}    # humble for Humble peers (their GIDs are 24 bytes)
  record: run.mcap              # optional: a rosbag2-readable recording
  gate:
    namespaces: [uav1]
    input: vision_msgs
    vision_msgs: {image_width: 640, image_height: 640, class_id: ugv, min_score: 0.3}
    predictor: {name: ann, model: default}
